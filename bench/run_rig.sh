#!/usr/bin/env bash
# Times 20 s of the open-loop knee rig (models/KneeRig/KneeRigOpenLoop.mo) in pneumo against
# the same equations hand-written for IDA + KLU (bench/handwritten/knee_openloop_handwritten.cpp),
# both at rtol 1e-6 with pneumo's nominal-scaled absolute tolerances, the median of N runs each;
# prints wall time, real-time factor, IDA statistics, the pneumo/hand-written ratio (with the tape
# interpreter and with simulate --compile), the ratios against the hand-written program with
# pneumo's vector kernels (--pneumo-kernels; pneumo's own lead is then its equations' code alone)
# and the largest relative difference of the two solutions (knee angle and both muscle pressures).
#
# usage: bench/run_rig.sh [BUILD_DIR] [--repeats N] [--max-diff X]
# Exit status: 0 ok, 1 a program is missing or failed, 3 the two sides disagree.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# field, median, compare_csv, ratio.
source "$root/bench/common.sh"
build=build
repeats=5
max_diff=1e-3
die() {
  echo "run_rig.sh: $*" >&2
  exit 1
}
while [[ $# -gt 0 ]]; do
  case $1 in
    --repeats) repeats=${2:?--repeats needs a value}; shift ;;
    --max-diff) max_diff=${2:?--max-diff needs a value}; shift ;;
    -h | --help) awk 'NR >= 2 && NR <= 10 { sub(/^# ?/, ""); print }' "$0"; exit 0 ;;
    -*) die "unknown option '$1' (see --help)" ;;
    *) build=$1 ;;
  esac
  shift
done
[[ $repeats =~ ^[1-9][0-9]*$ ]] || die "--repeats must be a positive integer"
[[ -d $build ]] || die "build directory '$build' does not exist"
build=$(cd "$build" && pwd)
pneumo=${PNEUMO:-$build/engine/cli/pneumo}
hw=$build/bench/handwritten/bench_knee_openloop_handwritten
[[ -x $pneumo ]] || die "$pneumo not found; build the pneumo target"
[[ -x $hw ]] || die "$hw not found; build the bench_knee_openloop_handwritten target"
work=$build/bench-rig
mkdir -p "$work"
model=$root/models/KneeRig/KneeRigOpenLoop.mo

"$hw" --check-jacobian > /dev/null || die "the hand-written Jacobian does not match finite differences"
# The native tapes are compiled once, into a cache of this run, before the timed runs.
export PNEUMO_CACHE=$work/cache
rm -rf "$PNEUMO_CACHE"
vars=rig.shank.phi,rig.flexor.p,rig.extensor.p
compile_line=$("$pneumo" simulate "$model" --stop 20 --vars "$vars" -o "$work/pneumo-native.csv" --compile \
  --stats 2>&1 >/dev/null | grep '^stats:') || die "pneumo --compile failed"
pn_ms=() nat_ms=() hw_ms=() hwk_ms=()
for _ in $(seq "$repeats"); do
  pn_line=$("$pneumo" simulate "$model" --stop 20 --vars "$vars" \
    -o "$work/pneumo.csv" --stats 2>&1 >/dev/null | grep '^stats:') || die "pneumo failed"
  pn_ms+=("$(field "$pn_line" simulate_ms)")
  nat_line=$("$pneumo" simulate "$model" --stop 20 --vars "$vars" --compile \
    -o "$work/pneumo-native.csv" --stats 2>&1 >/dev/null | grep '^stats:') || die "pneumo --compile failed"
  nat_ms+=("$(field "$nat_line" simulate_ms)")
  hw_line=$("$hw" --stop 20 -o "$work/handwritten.csv") || die "the hand-written program failed"
  hw_ms+=("$(field "$hw_line" simulate_ms)")
  hwk_line=$("$hw" --stop 20 --pneumo-kernels -o "$work/handwritten-kernels.csv") ||
    die "the hand-written program failed with --pneumo-kernels"
  hwk_ms+=("$(field "$hwk_line" simulate_ms)")
done
pn=$(median "${pn_ms[@]}")
nat=$(median "${nat_ms[@]}")
h=$(median "${hw_ms[@]}")
hk=$(median "${hwk_ms[@]}")
cmp -s "$work/handwritten.csv" "$work/handwritten-kernels.csv" ||
  die "the hand-written program wrote other values with pneumo's vector kernels"
diff=$(compare_csv "$work/handwritten.csv" "$work/pneumo.csv")
cmp -s "$work/pneumo.csv" "$work/pneumo-native.csv" || die "pneumo --compile wrote other values than the tape interpreter"
printf '%-20s %10s %9s %7s %9s %9s\n' side ms rt_factor steps residuals jacobians
for side in pneumo pneumo-compiled handwritten handwritten-kernels; do
  case $side in
    pneumo) line=$pn_line ms=$pn ;;
    pneumo-compiled) line=$nat_line ms=$nat ;;
    handwritten-kernels) line=$hwk_line ms=$hk ;;
    *) line=$hw_line ms=$h ;;
  esac
  awk -v s="$side" -v ms="$ms" -v st="$(field "$line" steps)" -v re="$(field "$line" residuals)" \
    -v ja="$(field "$line" jacobians)" \
    'BEGIN { printf "%-20s %10.1f %9.0f %7d %9d %9d\n", s, ms, 20000 / ms, st, re, ja }'
done
echo "ratio pneumo/handwritten: $(ratio "$pn" "$h") (tape interpreter), $(ratio "$nat" "$h") (--compile, the same values" \
  "bit for bit; compiling took $(field "$compile_line" compile_ms) ms once); median of $repeats runs;" \
  "dae_size $(field "$pn_line" dae_size) vs 12 states"
echo "ratio pneumo/handwritten with pneumo's vector kernels (--pneumo-kernels, the same values bit for bit):" \
  "$(ratio "$pn" "$hk") (tape interpreter), $(ratio "$nat" "$hk") (--compile)"
echo "largest relative difference (final row, all rows, column): $diff"
echo "rt_factor = 20 s of simulated time / wall time"
worst=$(awk '{ print $2 }' <<< "$diff")
awk -v w="$worst" -v m="$max_diff" 'BEGIN { exit !(w + 0 <= m + 0) }' || { echo "run_rig.sh: solutions differ by $worst (above $max_diff)" >&2; exit 3; }
