#!/usr/bin/env bash
# Events benchmark: a first-order plant under a 1 kHz sampled PI controller for 20 s (20 001 time
# events, bench/models/SampledPlant.mo) against the same plant under a continuous PI controller
# (bench/models/ContinuousPlant.mo), in pneumo and in the hand-written IDA + KLU program
# bench_sampled_handwritten, which restarts IDA at every sample the way pneumo does (with the
# first step after a sample learned from the sample before, --learned-restart).
# Builds nothing itself.
#
# usage: bench/run_events_bench.sh [BUILD_DIR] [--repeats N] [--interval DT] [--max-diff X]
#   BUILD_DIR      CMake build directory (default: build)
#   --repeats N    runs per program and case, the median is reported (default: 5)
#   --interval DT  output interval, s (default: 1e-3, the sample period)
#   --max-diff X   largest accepted relative difference of the solutions (default: 1e-6)
# Environment: PNEUMO overrides the pneumo binary (default: BUILD_DIR/engine/cli/pneumo).
# Exit status: 0 ok, 1 a program is missing or failed, 3 the two sides disagree.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# field, median, compare_csv, ratio.
source "$root/bench/common.sh"
build=build
repeats=5
interval=1e-3
max_diff=1e-6

die() {
  echo "run_events_bench.sh: $*" >&2
  exit 1
}
number='^[0-9.]+([eE][-+]?[0-9]+)?$'
while [[ $# -gt 0 ]]; do
  case $1 in
    --repeats) repeats=${2:?--repeats needs a value}; shift ;;
    --interval) interval=${2:?--interval needs a value}; shift ;;
    --max-diff) max_diff=${2:?--max-diff needs a value}; shift ;;
    -h | --help) awk 'NR >= 8 && NR <= 14 { sub(/^# ?/, ""); print }' "$0"; exit 0 ;;
    -*) die "unknown option '$1' (see --help)" ;;
    *) build=$1 ;;
  esac
  shift
done
[[ $repeats =~ ^[1-9][0-9]*$ ]] || die "--repeats must be a positive integer"
[[ $interval =~ $number ]] || die "--interval must be a number"
[[ $max_diff =~ $number ]] || die "--max-diff must be a number"
[[ -d $build ]] || die "build directory '$build' does not exist"
build=$(cd "$build" && pwd)

hw=$build/bench/handwritten/bench_sampled_handwritten
pneumo=${PNEUMO:-$build/engine/cli/pneumo}
[[ -x $hw ]] || die "$hw not found; build it with:
  cmake --build $build --target bench_sampled_handwritten"
[[ -x $pneumo ]] || die "pneumo binary not found at $pneumo; build it with:
  cmake --build $build --target pneumo
or set PNEUMO=/path/to/pneumo"

# Settings shared by both sides. The models' variables have no nominal value, so pneumo's
# atol is absolute, as the hand-written program's is. Plant and controller parameters are the
# defaults of both the models and the hand-written program (T = 0.5, K = 2, Ts = 1e-3,
# kp = 0.8, ki = 2, r = 1).
stop=20
rtol=1e-6
atol=1e-8
columns=x,u,I,err
sampled_mo=$root/bench/models/SampledPlant.mo
continuous_mo=$root/bench/models/ContinuousPlant.mo
work=$build/bench-run
mkdir -p "$work"

"$hw" --check-jacobian || die "bench_sampled_handwritten --check-jacobian failed"

# Runs one case $repeats times on both sides, interleaved; sets result_* variables.
run_case() {
  local label=$1 model=$2
  shift 2
  local hw_csv=$work/events_${label}_handwritten.csv pn_csv=$work/events_${label}_pneumo.csv
  local hw_sim=() pn_sim=() pn_ready=() line err
  for ((rep = 0; rep < repeats; rep++)); do
    line=$("$hw" "$@" --stop "$stop" --interval "$interval" --rtol "$rtol" --atol "$atol" \
      -o "$hw_csv") || die "bench_sampled_handwritten $* failed"
    line=$(grep '^handwritten:' <<<"$line") || die "bench_sampled_handwritten printed no summary"
    hw_sim+=("$(field "$line" simulate_ms)")
    result_hw_counts="$(field "$line" steps)/$(field "$line" residuals)/$(field "$line" jacobians)"
    result_hw_rows=$(field "$line" rows)
    result_hw_events=$(field "$line" events)
    result_hw_restarts=$(field "$line" restarts)
    err=$("$pneumo" simulate "$model" --stop "$stop" --interval "$interval" --rtol "$rtol" \
      --atol "$atol" --vars "$columns" -o "$pn_csv" --stats 2>&1 >/dev/null) ||
      die "pneumo simulate $model failed:
$err"
    line=$(grep '^stats:' <<<"$err") || die "pneumo printed no 'stats:' line on stderr:
$err"
    pn_ready+=("$(field "$line" parse_to_ready_ms)")
    pn_sim+=("$(field "$line" simulate_ms)")
    result_pn_counts="$(field "$line" steps)/$(field "$line" residuals)/$(field "$line" jacobians)"
    result_pn_rows=$(field "$line" rows)
  done
  result_hw_sim=$(median "${hw_sim[@]}")
  result_pn_sim=$(median "${pn_sim[@]}")
  result_pn_ready=$(median "${pn_ready[@]}")
  result_diff=$(compare_csv "$hw_csv" "$pn_csv")
}

printf 'events benchmark: median of %d runs, %s s, rtol=%s, atol=%s (absolute),' \
  "$repeats" "$stop" "$rtol" "$atol"
printf ' output every %s s\n' "$interval"
printf 'plant T x'"'"' + x = K u + 0.2 sin(2 pi t);'
printf ' PI controller sampled every 1e-3 s (zero-order hold) or continuous\n'
printf 'both sides write a row at every output time'
printf ' and a left- and a right-limit row at every event\n\n'

rows=()
counts=()
mismatches=()
declare -A pn_ms hw_ms
for label in sampled continuous; do
  if [[ $label == sampled ]]; then
    # pneumo sizes the first step after a sample from the sample before (simulate --restart
    # learned, the default): the hand-written loop does the same.
    run_case sampled "$sampled_mo" --learned-restart
  else
    run_case continuous "$continuous_mo" --continuous
  fi
  pn_ms[$label]=$result_pn_sim
  hw_ms[$label]=$result_hw_sim
  read -r _ diff_all diff_column <<<"$result_diff"
  if [[ $result_diff == n/a* ]]; then
    diff_all=$result_diff diff_column=""
    mismatches+=("$label: $result_diff")
  elif awk -v d="$diff_all" -v lim="$max_diff" 'BEGIN { exit !(d + 0 > lim + 0) }'; then
    mismatches+=("$label: solutions differ by $diff_all (relative) in $diff_column")
  fi
  row="$(printf '%-11s %12s %11s %11s %8s %7s %7s %8s %10s  %s' "$label" "$result_pn_ready" \
    "$result_pn_sim" "$result_hw_sim" "$(ratio "$result_pn_sim" "$result_hw_sim")" \
    "$result_pn_rows" "$result_hw_events" "$result_hw_restarts" "$diff_all" "$diff_column")"
  rows+=("${row%"${row##*[! ]}"}")
  counts+=("$(printf '%-11s %24s %24s' "$label" "$result_pn_counts" "$result_hw_counts")")
  [[ $result_pn_rows == "$result_hw_rows" ]] ||
    mismatches+=("$label: pneumo wrote $result_pn_rows rows, hand-written $result_hw_rows")
done

printf '%-11s %12s %11s %11s %8s %7s %7s %8s %10s  %s\n' case pn_ready_ms pn_sim_ms hw_sim_ms \
  pn/hw rows events restarts diff_all "worst column"
printf '%s\n' "${rows[@]}"
printf '\n%-11s %24s %24s\n' case "pneumo steps/res/jac" "handwritten steps/res/jac"
printf '%s\n' "${counts[@]}"

pn_x=$(ratio "${pn_ms[sampled]}" "${pn_ms[continuous]}")
hw_x=$(ratio "${hw_ms[sampled]}" "${hw_ms[continuous]}")
target_x=$(ratio "${pn_ms[sampled]}" "${hw_ms[sampled]}")
printf '\nsampled / continuous simulate_ms: pneumo %s, hand-written %s\n' "$pn_x" "$hw_x"
if awk -v x="$target_x" 'BEGIN { exit !(x + 0 <= 1.5) }'; then verdict=met; else verdict=MISSED; fi
printf 'target pneumo sampled / hand-written sampled <= 1.5: %s (%s)\n' "$target_x" "$verdict"
printf '\npn/hw    = pneumo simulate_ms / hand-written simulate_ms\n'
printf 'events   = time events handled (hand-written count; pneumo does not print one),'
printf ' restarts = IDAReInit calls\n'
printf 'diff_all = max |pneumo - hand-written| / max(|pneumo|, |hand-written|) over all rows\n'
printf 'CSV files: %s/events_*.csv\n' "$work"

if [[ ${#mismatches[@]} -gt 0 ]]; then
  printf '\nWARNING: the two sides disagree (limit %s):\n' "$max_diff" >&2
  printf '  %s\n' "${mismatches[@]}" >&2
  exit 3
fi
