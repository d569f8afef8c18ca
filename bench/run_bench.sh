#!/usr/bin/env bash
# Benchmarks pneumo against the hand-written IDA + KLU programs on the tank example and the
# volume chain, and prints the pneumo/hand-written ratios. Builds nothing itself.
# The chain runs twice: chainN with the orifices' isothermal option (useStreamTemperature =
# false), the same equations as the hand-written program, and chainNs with the library's
# default stream temperature, whose inStream() mixing at every volume port forms one algebraic
# loop; with isothermal volumes its solution is the same (every enthalpy is cp*T0). chainNt
# has the library defaults and Chambers.VolumeTwoPort: no three-way connections, no loop.
#
# usage: bench/run_bench.sh [BUILD_DIR] [--handwritten-only] [--repeats N] [--n-volumes N]
#   BUILD_DIR           CMake build directory (default: build)
#   --handwritten-only  skip pneumo (for testing the hand-written half)
#   --repeats N         runs per program and case, the median is reported (default: 5)
#   --n-volumes N       volumes in the chain (default: 50)
#   --max-diff X        largest accepted relative difference of the solutions (default: 1e-4)
#   --hw-tstop-each-output  make the hand-written programs stop IDA at every output time
#                       (default: IDA steps freely and interpolates outputs, as pneumo does)
# Environment: PNEUMO overrides the pneumo binary (default: BUILD_DIR/engine/cli/pneumo).
# Exit status: 0 ok, 1 a program is missing or failed, 3 the two sides disagree.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# field, median, compare_csv, ratio.
source "$root/bench/common.sh"
build=build
handwritten_only=0
repeats=5
n_volumes=50
max_diff=1e-4
hw_stepping=()
hw_stepping_text="IDA steps freely and interpolates outputs on both sides"

# Command line.
die() {
  echo "run_bench.sh: $*" >&2
  exit 1
}
while [[ $# -gt 0 ]]; do
  case $1 in
    --handwritten-only) handwritten_only=1 ;;
    --repeats) repeats=${2:?--repeats needs a value}; shift ;;
    --n-volumes) n_volumes=${2:?--n-volumes needs a value}; shift ;;
    --max-diff) max_diff=${2:?--max-diff needs a value}; shift ;;
    --hw-tstop-each-output)
      hw_stepping=(--tstop-each-output)
      hw_stepping_text="hand-written IDA stops at every output time (pneumo steps freely)"
      ;;
    -h | --help) awk 'NR >= 9 && NR <= 18 { sub(/^# ?/, ""); print }' "$0"; exit 0 ;;
    -*) die "unknown option '$1' (see --help)" ;;
    *) build=$1 ;;
  esac
  shift
done
[[ $repeats =~ ^[1-9][0-9]*$ ]] || die "--repeats must be a positive integer"
[[ $n_volumes =~ ^[1-9][0-9]*$ ]] || die "--n-volumes must be a positive integer"
[[ $max_diff =~ ^[0-9.]+([eE][-+]?[0-9]+)?$ ]] || die "--max-diff must be a number"
[[ -d $build ]] || die "build directory '$build' does not exist"
build=$(cd "$build" && pwd)

# Programs under test.
hw_tank=$build/bench/handwritten/bench_tank_handwritten
hw_chain=$build/bench/handwritten/bench_chain_handwritten
pneumo=${PNEUMO:-$build/engine/cli/pneumo}
for exe in "$hw_tank" "$hw_chain"; do
  [[ -x $exe ]] || die "$exe not found; build it with:
  cmake --build $build --target bench_tank_handwritten bench_chain_handwritten"
done
if [[ $handwritten_only -eq 0 && ! -x $pneumo ]]; then
  die "pneumo binary not found at $pneumo; build it with:
  cmake --build $build --target pneumo
or set PNEUMO=/path/to/pneumo, or run with --handwritten-only to time the hand-written side"
fi

# Orifice parameters: the component library's defaults when its source exists.
orifice_mo=$root/components/Pneumo/Restrictions/OrificeISO6358.mo
C=4e-9 b=0.3 m=0.5 pr_lam=0.999 orifice_source="built-in defaults (no $orifice_mo)"
library_default() {
  # Number in the first "parameter ... NAME[(modifiers)] = NUMBER" line of file $1, NAME = $2.
  awk -v name="$2" '
    /parameter/ && match($0, "[^A-Za-z0-9_.]" name "[ \t]*(\\([^)]*\\))?[ \t]*=[ \t]*[-+0-9.eE]+") {
      s = substr($0, RSTART, RLENGTH)
      sub(/^.*=[ \t]*/, "", s)
      print s
      exit
    }' "$1"
}
if [[ -f $orifice_mo ]]; then
  orifice_source="defaults of $orifice_mo"
  v=$(library_default "$orifice_mo" C) && [[ -n $v ]] && C=$v
  v=$(library_default "$orifice_mo" b) && [[ -n $v ]] && b=$v
  v=$(library_default "$orifice_mo" subsonicIndex) && [[ -n $v ]] && m=$v
  v=$(library_default "$orifice_mo" pr_lam) && [[ -n $v ]] && pr_lam=$v
fi

# Solver settings shared by both sides. pneumo scales atol by each variable's nominal
# (1e5 Pa for pressures); the hand-written programs use atol_i = atol * nominal to match.
interval=1e-3
rtol=1e-6
atol=1e-8
nominal=1e5
tank_stop=1
chain_stop=2
orifice_args=(--C "$C" --b "$b" --m "$m" --pr-lam "$pr_lam")
tank_args=(--V 1e-4 --p0 6e5 --p-ambient 1e5)
tank_gen_args=(--V 1e-4 --p0 6e5 --p-ambient 1e5)
chain_args=(--N "$n_volumes" --V 1e-5 --p-start 1e5 --p-supply 6e5 --p-exhaust 1e5)
chain_gen_args=(--V 1e-5 --p-start 1e5 --p-supply 6e5 --p-exhaust 1e5)

# Scratch directory for generated models and CSV files.
work=$build/bench-run
mkdir -p "$work"
"$root/bench/models/gen_tank.sh" "${orifice_args[@]}" "${tank_gen_args[@]}" --stop "$tank_stop" \
  --interval "$interval" --rtol "$rtol" >"$work/Tank.mo"
"$root/bench/models/gen_chain.sh" "$n_volumes" "${orifice_args[@]}" "${chain_gen_args[@]}" \
  --stop "$chain_stop" --interval "$interval" --rtol "$rtol" --stream-temperature false \
  >"$work/VolumeChain$n_volumes.mo"
"$root/bench/models/gen_chain.sh" "$n_volumes" "${orifice_args[@]}" "${chain_gen_args[@]}" \
  --stop "$chain_stop" --interval "$interval" --rtol "$rtol" >"$work/VolumeChain${n_volumes}s.mo"
"$root/bench/models/gen_chain.sh" "$n_volumes" "${orifice_args[@]}" "${chain_gen_args[@]}" \
  --stop "$chain_stop" --interval "$interval" --rtol "$rtol" --two-port >"$work/VolumeChain${n_volumes}t.mo"

# Analytic Jacobians of the hand-written programs against finite differences.
for exe in "$hw_tank" "$hw_chain"; do
  extra=()
  [[ $exe == "$hw_chain" ]] && extra=(--N "$n_volumes")
  "$exe" --check-jacobian "${orifice_args[@]}" "${extra[@]}" ||
    die "$(basename "$exe") --check-jacobian failed"
done

# Runs one case: the hand-written program and pneumo, each $repeats times; sets result_* vars.
run_case() {
  local label=$1 exe=$2 model=$3 stop=$4
  shift 4
  local hw_csv=$work/${label}_handwritten.csv pn_csv=$work/${label}_pneumo.csv
  local hw_setup=() hw_sim=() pn_ready=() pn_sim=() line err
  for ((r = 0; r < repeats; r++)); do
    line=$("$exe" "$@" "${hw_stepping[@]}" --stop "$stop" --interval "$interval" --rtol "$rtol" \
      --atol "$atol" --nominal "$nominal" -o "$hw_csv") || die "$(basename "$exe") failed"
    line=$(grep '^handwritten:' <<<"$line") || die "$(basename "$exe") printed no summary line"
    hw_setup+=("$(field "$line" setup_ms)")
    hw_sim+=("$(field "$line" simulate_ms)")
    result_hw_counts="$(field "$line" steps)/$(field "$line" residuals)/$(field "$line" jacobians)"
    if [[ $handwritten_only -eq 0 ]]; then
      # pneumo writes the same columns as the hand-written program.
      local columns
      columns=$(head -n 1 "$hw_csv" | cut -d, -f2-)
      err=$("$pneumo" simulate "$model" --stop "$stop" --interval "$interval" --rtol "$rtol" \
        --atol "$atol" --vars "$columns" -o "$pn_csv" --stats 2>&1 >/dev/null) ||
        die "pneumo simulate $model failed:
$err"
      line=$(grep '^stats:' <<<"$err") || die "pneumo printed no 'stats:' line on stderr:
$err"
      pn_ready+=("$(field "$line" parse_to_ready_ms)")
      pn_sim+=("$(field "$line" simulate_ms)")
      result_pn_counts="$(field "$line" steps)/$(field "$line" residuals)/$(field "$line" jacobians)"
    fi
  done
  result_hw_setup=$(median "${hw_setup[@]}")
  result_hw_sim=$(median "${hw_sim[@]}")
  if [[ $handwritten_only -eq 0 ]]; then
    result_pn_ready=$(median "${pn_ready[@]}")
    result_pn_sim=$(median "${pn_sim[@]}")
    result_diff=$(compare_csv "$hw_csv" "$pn_csv")
  else
    result_pn_ready=- result_pn_sim=- result_pn_counts=- result_diff=-
  fi
}

# Benchmark both cases, then print the tables.
printf 'pneumo benchmark: median of %d runs, rtol=%s, atol=%s x nominal %s Pa, output every %s s\n' \
  "$repeats" "$rtol" "$atol" "$nominal" "$interval"
printf 'stepping: %s\n' "$hw_stepping_text"
printf 'orifice: C=%s b=%s m=%s pr_lam=%s (%s)\n\n' "$C" "$b" "$m" "$pr_lam" "$orifice_source"
rows=()
counts=()
mismatches=()
for case_name in tank chain chain_stream chain_two_port; do
  if [[ $case_name == tank ]]; then
    label=tank
    run_case tank "$hw_tank" "$work/Tank.mo" "$tank_stop" "${orifice_args[@]}" \
      "${tank_args[@]}"
  elif [[ $case_name == chain ]]; then
    label="chain$n_volumes"
    run_case "$label" "$hw_chain" "$work/VolumeChain$n_volumes.mo" "$chain_stop" \
      "${orifice_args[@]}" "${chain_args[@]}"
  elif [[ $case_name == chain_stream ]]; then
    label="chain${n_volumes}s"
    run_case "$label" "$hw_chain" "$work/VolumeChain${n_volumes}s.mo" "$chain_stop" \
      "${orifice_args[@]}" "${chain_args[@]}"
  else
    label="chain${n_volumes}t"
    run_case "$label" "$hw_chain" "$work/VolumeChain${n_volumes}t.mo" "$chain_stop" \
      "${orifice_args[@]}" "${chain_args[@]}"
  fi
  # Agreement of the two solutions: a number pair when comparable, else the reason.
  read -r diff_final diff_all diff_column <<<"$result_diff"
  if [[ $result_diff == - ]]; then
    diff_final=- diff_all=- diff_column=-
  elif [[ $result_diff == n/a* ]]; then
    diff_final=$result_diff diff_all="" diff_column=""
    mismatches+=("$label: $result_diff")
  elif awk -v d="$diff_all" -v lim="$max_diff" 'BEGIN { exit !(d + 0 > lim + 0) }'; then
    mismatches+=("$label: solutions differ by $diff_all (relative) in $diff_column")
  fi
  row="$(printf '%-9s %12s %12s %8s %12s %12s %8s %10s %10s  %s' "$label" "$result_pn_ready" \
    "$result_hw_setup" "$(ratio "$result_pn_ready" "$result_hw_setup")" "$result_pn_sim" \
    "$result_hw_sim" "$(ratio "$result_pn_sim" "$result_hw_sim")" "$diff_final" "$diff_all" \
    "$diff_column")"
  rows+=("${row%"${row##*[! ]}"}")
  counts+=("$(printf '%-9s %24s %24s' "$label" "$result_pn_counts" "$result_hw_counts")")
done

printf '%-9s %12s %12s %8s %12s %12s %8s %10s %10s  %s\n' case pn_ready_ms hw_setup_ms ready_x \
  pn_sim_ms hw_sim_ms sim_x diff_final diff_all "worst column"
printf '%s\n' "${rows[@]}"
printf '\n%-9s %24s %24s\n' case "pneumo steps/res/jac" "handwritten steps/res/jac"
printf '%s\n' "${counts[@]}"
printf '\nchain%ss = the chain with the default orifices (upstream temperature from the mixed\n' "$n_volumes"
printf '           stream enthalpy), against the same hand-written program as chain%s\n' "$n_volumes"
printf 'ready_x  = pneumo parse_to_ready_ms / hand-written setup_ms\n'
printf 'sim_x    = pneumo simulate_ms / hand-written simulate_ms\n'
printf 'diff_*   = max |pneumo - hand-written| / max(|pneumo|, |hand-written|),'
printf ' over the final row / over all rows\n'
printf 'CSV files and generated models: %s\n' "$work"

# Flag solutions that do not agree: the timings would not compare the same problem.
if [[ ${#mismatches[@]} -gt 0 ]]; then
  printf '\nWARNING: the two sides disagree (limit %s):\n' "$max_diff" >&2
  printf '  %s\n' "${mismatches[@]}" >&2
  exit 3
fi
