#!/usr/bin/env bash
# Arrays against scalars: the 50-volume chain written with arrays of components and a
# for-equation of connect() (bench/models/gen_array_chain.sh --arrays) against the same chain
# written out in scalars, both run by the same pneumo binary. Prints the medians of
# parse_to_ready_ms (reading, flattening, compiling), of the solve time (simulate_ms minus
# write_ms) and of the whole process's CPU time, with the ratios arrays / scalars, and checks that the two CSVs hold the same rows
# bit for bit. Builds nothing itself.
#
# usage: bench/run_arrays.sh [BUILD_DIR] [--repeats N] [--volumes N]
#   BUILD_DIR     CMake build directory (default: build)
#   --repeats N   runs of each model, the median is reported (default: 7)
#   --volumes N   volumes in the chain (default: 50)
# Environment: PNEUMO overrides the pneumo binary (default: BUILD_DIR/engine/cli/pneumo).
# Exit status: 0 ok, 1 a program is missing or failed, or the two results differ.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# field, median, solve_of.
source "$root/bench/common.sh"
build=build
repeats=7
volumes=50

die() {
  echo "run_arrays.sh: $*" >&2
  exit 1
}
while [[ $# -gt 0 ]]; do
  case $1 in
    --repeats) repeats=${2:?--repeats needs a value}; shift ;;
    --volumes) volumes=${2:?--volumes needs a value}; shift ;;
    -h | --help) awk 'NR >= 9 && NR <= 14 { sub(/^# ?/, ""); print }' "$0"; exit 0 ;;
    -*) die "unknown option '$1' (see --help)" ;;
    *) build=$1 ;;
  esac
  shift
done
[[ $repeats =~ ^[1-9][0-9]*$ ]] || die "--repeats must be a positive integer"
[[ $volumes =~ ^[1-9][0-9]*$ ]] || die "--volumes must be a positive integer"
[[ -d $build ]] || die "build directory '$build' does not exist"
build=$(cd "$build" && pwd)
pneumo=${PNEUMO:-$build/engine/cli/pneumo}
[[ -x $pneumo ]] || die "pneumo binary not found at $pneumo; build it with:
  cmake --build $build --target pneumo
or set PNEUMO=/path/to/pneumo"
work=$build/bench-run/arrays
mkdir -p "$work"
gen=$root/bench/models/gen_array_chain.sh
"$gen" "$volumes" --arrays >"$work/ArrayChain.mo"
"$gen" "$volumes" >"$work/ScalarChain.mo"

# One run of a model; appends its parse_to_ready_ms, solve time and the process's CPU time
# (user + system, ms: steadier than wall times on a loaded machine) to the named arrays.
run_once() {
  local model=$1 out=$2 line TIMEFORMAT='%3U %3S'
  local -n ready_list=$3 solve_list=$4 cpu_list=$5
  { time "$pneumo" simulate "$work/$model.mo" -o "$work/$out.csv" --stats >"$work/stdout.txt" \
    2>"$work/stderr.txt"; } 2>"$work/time.txt" || die "pneumo simulate $model failed:
$(cat "$work/stderr.txt")"
  line=$(grep '^stats:' "$work/stderr.txt") || die "no stats: line from $model"
  ready_list+=("$(field "$line" parse_to_ready_ms)")
  solve_list+=("$(solve_of "$line")")
  cpu_list+=("$(awk 'END { print 1000 * ($1 + $2) }' "$work/time.txt")")
}

# The two models alternate, so a change of machine load affects both alike.
scalar_ready_runs=() scalar_solve_runs=() scalar_cpu_runs=()
array_ready_runs=() array_solve_runs=() array_cpu_runs=()
for ((r = 0; r < repeats; r++)); do
  # Which goes first alternates too.
  if ((r % 2 == 0)); then
    run_once ScalarChain scalars scalar_ready_runs scalar_solve_runs scalar_cpu_runs
    run_once ArrayChain arrays array_ready_runs array_solve_runs array_cpu_runs
  else
    run_once ArrayChain arrays array_ready_runs array_solve_runs array_cpu_runs
    run_once ScalarChain scalars scalar_ready_runs scalar_solve_runs scalar_cpu_runs
  fi
done
scalar_ready=$(median "${scalar_ready_runs[@]}") scalar_solve=$(median "${scalar_solve_runs[@]}")
array_ready=$(median "${array_ready_runs[@]}") array_solve=$(median "${array_solve_runs[@]}")
scalar_cpu=$(median "${scalar_cpu_runs[@]}") array_cpu=$(median "${array_cpu_runs[@]}")

# Same rows, bit for bit (the headers differ: volume_1.p against volume[1].p).
if ! cmp -s <(tail -n +2 "$work/scalars.csv") <(tail -n +2 "$work/arrays.csv"); then
  die "the array chain and the scalar chain give different results ($work/*.csv)"
fi

echo "volume chain, $volumes volumes, median of $repeats runs each (results identical bit for bit)"
printf '%-22s %12s %12s %8s\n' "" scalars arrays ratio
awk -v s="$scalar_ready" -v a="$array_ready" \
  'BEGIN { printf "%-22s %12.1f %12.1f %8.3f\n", "parse_to_ready_ms", s, a, a / s }'
awk -v s="$scalar_solve" -v a="$array_solve" \
  'BEGIN { printf "%-22s %12.1f %12.1f %8.3f\n", "solve_ms", s, a, a / s }'
awk -v s="$scalar_cpu" -v a="$array_cpu" \
  'BEGIN { printf "%-22s %12.1f %12.1f %8.3f\n", "process_cpu_ms", s, a, a / s }'
