#!/usr/bin/env bash
# Sampled closed loops (issue 27): the main job, KneeRigEPSMC for 20 s under its 1 kHz controller
# (20 000 sample restarts), in one run on one machine:
#   ida-before   pneumo simulate --restart ida (IDA's own first step after every sample, as before)
#   ida          pneumo simulate (the default: the first step learned from the previous sample)
#   base         the same with another pneumo binary, e.g. a build of an earlier commit (BASE_PNEUMO)
#   fixed-sdirk2 pneumo simulate --solver sdirk2 --step 1e-3 (the generated code's integrator)
#   sil          the generated SIL (pneumo codegen --step 1e-3, SDIRK2), its own wall time
# each with the time (median of --repeats; simulate_ms of --stats, wall time for the SIL), IDA's
# steps and Jacobians, and against an IDA run at rtol 1e-9 (written once): MaxError and mean
# error (seed eq. 34: |theta_d - theta| over t >= 1, in deg; the tools/setup figures) and the
# largest and mean deviation of theta from the reference's theta at the reference's rows.
# Then the sampled PI benchmark (bench/models/SampledPlant.mo) against the hand-written IDA loop
# bench_sampled_handwritten, both with IDA's first step and both with the learned one.
# Builds nothing itself.
#
# usage: bench/run_sampled_bench.sh [BUILD_DIR] [--repeats N]
# Environment: BASE_PNEUMO=/path/to/pneumo adds the "base" row.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
source "$root/bench/common.sh"
build=build
repeats=3
while [[ $# -gt 0 ]]; do
  case $1 in
    --repeats) repeats=${2:?--repeats needs a value}; shift ;;
    -h | --help) awk 'NR >= 2 && NR <= 18 { sub(/^# ?/, ""); print }' "$0"; exit 0 ;;
    -*) echo "run_sampled_bench.sh: unknown option '$1'" >&2; exit 1 ;;
    *) build=$1 ;;
  esac
  shift
done
[[ $repeats =~ ^[1-9][0-9]*$ ]] || { echo "run_sampled_bench.sh: --repeats must be a positive integer" >&2; exit 1; }
build=$(cd "$build" && pwd)
pneumo=$build/engine/cli/pneumo
hw=$build/bench/handwritten/bench_sampled_handwritten
for exe in "$pneumo" "$hw"; do
  [[ -x $exe ]] || { echo "run_sampled_bench.sh: $exe not found; build the pneumo and bench_sampled_handwritten targets" >&2; exit 1; }
done
model=$root/models/KneeRig/KneeRigEPSMC.mo
work=$build/bench-sampled
mkdir -p "$work"
job=(--stop 20 --vars theta_deg,theta_d_deg)

# MaxError and mean error of RUN.csv (seed eq. 34), and theta's deviation from REF.csv at the
# times both have (the last row at a time: the right limit at a sample).
errors() {
  awk -F, '
    FNR == 1 { file++; next }
    file == 1 { ref[sprintf("%.6f", $1)] = $2; next }
    {
      if ($1 >= 1) { e = $3 - $2; if (e < 0) e = -e; if (e > m) m = e; s += e; n++ }
      key = sprintf("%.6f", $1)
      if (key in ref) { d = $2 - ref[key]; if (d < 0) d = -d; last[key] = d }
    }
    END {
      for (k in last) { if (last[k] > dm) dm = last[k]; ds += last[k]; dn++ }
      printf "%.4f %.4f %.2e %.2e", m, s / n, dm, ds / dn
    }' "$2" "$1"
}

ref=$work/reference_rtol1e-9.csv
[[ -s $ref ]] || "$pneumo" simulate "$model" "${job[@]}" --rtol 1e-9 -o "$ref" 2>/dev/null

printf '%-13s %10s %9s %9s %10s %10s %10s %10s\n' run time_ms steps jacobians MaxError mean_err dev_max dev_mean
# One pneumo row: label, binary, options. The fixed-step rows are timed with the model's output
# interval (10 ms) and compared with a run writing every 1 ms step.
pneumo_row() {
  local label=$1 exe=$2
  shift 2
  local csv=$work/$label.csv times=() line
  for ((r = 0; r < repeats; r++)); do
    line=$("$exe" simulate "$model" "${job[@]}" "$@" -o "$csv" --stats 2>&1 >/dev/null | grep '^stats:')
    times+=("$(field "$line" simulate_ms)")
  done
  if [[ $label == fixed-* ]]; then "$exe" simulate "$model" "${job[@]}" "$@" --interval 1e-3 -o "$csv" 2>/dev/null; fi
  read -r m s dm ds <<<"$(errors "$csv" "$ref")"
  printf '%-13s %10.1f %9s %9s %10s %10s %10s %10s\n' "$label" "$(median "${times[@]}")" \
    "$(field "$line" steps)" "$(field "$line" jacobians)" "$m" "$s" "$dm" "$ds"
}
pneumo_row ida-before "$pneumo" --restart ida
pneumo_row ida "$pneumo"
[[ -n ${BASE_PNEUMO:-} ]] && pneumo_row base "$BASE_PNEUMO"
pneumo_row fixed-sdirk2 "$pneumo" --solver sdirk2 --step 1e-3

gen=$work/gen_epsmc
"$pneumo" codegen "$model" --step 1e-3 -o "$gen" >/dev/null
cmake -S "$gen" -B "$gen/build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$gen/build" -j2 >/dev/null
sil_exe=$(ls "$gen"/build/*_sil)
sil_times=()
for ((r = 0; r < repeats; r++)); do
  start=$(date +%s%N)
  "$sil_exe" --stop 20 -o "$work/sil_timed.csv" >/dev/null 2>&1
  sil_times+=("$(((($(date +%s%N) - start) / 1000)))")
done
"$sil_exe" --stop 20 --interval 1e-3 -o "$work/sil_all.csv" >/dev/null 2>&1
# The SIL writes every variable: keep time, theta_deg, theta_d_deg.
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i } { print $1 "," $c["theta_deg"] "," $c["theta_d_deg"] }' \
  "$work/sil_all.csv" >"$work/sil.csv"
read -r m s dm ds <<<"$(errors "$work/sil.csv" "$ref")"
printf '%-13s %10.1f %9s %9s %10s %10s %10s %10s\n' sil "$(median "${sil_times[@]}" | awk '{ print $1 / 1000 }')" \
  20000 - "$m" "$s" "$dm" "$ds"
read -r m s dm ds <<<"$(errors "$ref" "$ref")"
printf '%-13s %10s %9s %9s %10s %10s %10s %10s\n' reference - - - "$m" "$s" "$dm" "$ds"
echo "time_ms: simulate_ms of --stats (pneumo), wall time of the whole program (sil: start-up and its"
echo "CSV of every variable every 10 ms included); fixed-sdirk2 and sil timed writing every 10 ms, their"
echo "errors from a second run writing every 1 ms step"

# The sampled PI benchmark: pneumo and the hand-written restart loop, with each first step.
echo
printf '%-22s %12s %12s %9s %9s\n' "sampled PI, 20 s" pneumo_ms handwritten_ms ratio steps
pi=$root/bench/models/SampledPlant.mo
for variant in ida learned; do
  pn=() hwt=()
  hw_flag=()
  [[ $variant == learned ]] && hw_flag=(--learned-restart)
  for ((r = 0; r < repeats; r++)); do
    line=$("$pneumo" simulate "$pi" --stop 20 --interval 1e-3 --rtol 1e-6 --atol 1e-8 --vars x,u,I,err \
      --restart "$variant" -o "$work/pi_$variant.csv" --stats 2>&1 >/dev/null | grep '^stats:')
    pn+=("$(field "$line" simulate_ms)")
    hline=$("$hw" --stop 20 --interval 1e-3 --rtol 1e-6 --atol 1e-8 "${hw_flag[@]}" -o "$work/pi_hw_$variant.csv" | grep '^handwritten:')
    hwt+=("$(field "$hline" simulate_ms)")
  done
  p=$(median "${pn[@]}") h=$(median "${hwt[@]}")
  printf '%-22s %12.1f %12.1f %9s %9s\n' "restart $variant" "$p" "$h" "$(ratio "$p" "$h")" \
    "$(field "$line" steps)/$(field "$hline" steps)"
done
echo "ratio = pneumo / hand-written (at or below 1: pneumo no slower); steps = pneumo/hand-written"
