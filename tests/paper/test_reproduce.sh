#!/usr/bin/env bash
# The experiment driver on a short horizon (--quick: 12 tuning evaluations, 3 sampled rigs):
# results.csv has one row per run with the required header and names, the robustness rows
# number their rigs, and report.md's tables are the numbers of results.csv.
set -euo pipefail
build=$1
source_dir=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
BUILD=$build "$source_dir/examples/paper/reproduce" "$out" --quick > "$out/log.txt"
passed=0
failed=0
check() {
  if eval "$2"; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAILED: $1"; fi
}
check "header" '[[ $(head -n 1 "$out/results.csv") == "experiment,controller,load_kg,freq_hz,max_error_deg,mean_error_deg,sample" ]]'
# 8 runs of the test set per controller, and 3 rigs x 5 runs per controller.
check "32 + 60 runs" '[[ $(($(wc -l < "$out/results.csv") - 1)) -eq 92 ]]'
check "names" '! awk -F, "NR > 1 && (\$1 !~ /^(table3|table4|frequency|gait|robustness)$/ || \$2 !~ /^(EPSMC|PSMC|PID|FUZZY)$/)" "$out/results.csv" | grep -q .'
check "four table4 loads" '[[ $(grep -c "^table4,EPSMC" "$out/results.csv") -eq 4 ]]'
check "sample only in robustness rows" '! awk -F, "NR > 1 && ((\$1 == \"robustness\") != (\$7 != \"\"))" "$out/results.csv" | grep -q .'
check "rigs 0-2 per controller" '[[ $(awk -F, "\$1 == \"robustness\" && \$2 == \"PID\" { print \$7 }" "$out/results.csv" | sort -u | tr "\n" " ") == "0 1 2 " ]]'
check "errors are numbers" '! awk -F, "NR > 1 && \$1 != \"robustness\" && !(\$5 + 0 >= 0 && \$6 + 0 >= 0 && \$5 + 0 >= \$6 + 0)" "$out/results.csv" | grep -q .'
check "convergence logged" '[[ $(grep -c "^EPSMC," "$out/convergence.csv") -eq 12 ]]'
check "frequency check" '[[ $(($(wc -l < "$out/frequency_check.csv") - 1)) -eq 24 ]]'
# 4 controllers x 2 amplitudes x 2 frequencies, and 4 controllers x 1 hose x 2 loads (--quick).
check "frequency-amplitude runs" '[[ $(($(wc -l < "$out/frequency_amplitude.csv") - 1)) -eq 16 ]]'
check "hose runs" '[[ $(($(wc -l < "$out/hoses.csv") - 1)) -eq 8 ]]'
check "hose section" 'grep -q "^## Hoses between the valves and the muscles" "$out/report.md"'
check "start-up and last cycle in the diagnostics" '[[ $(head -n 1 "$out/diagnostics.csv") == *",startup_max_error_deg,last_cycle_max_error_deg" ]]'
check "IDA cross-check" '[[ $(($(wc -l < "$out/ida_check.csv") - 1)) -eq 4 ]]'
# Every Table 3 row of the report carries the values of results.csv.
while IFS=, read -r exp ctrl load freq max mean sample; do
  [[ $exp == table3 ]] || continue
  row=$(printf '| %s | %.2f | %.2f |' "$ctrl" "$max" "$mean")
  check "report row $ctrl" 'grep -qF "$row" "$out/report.md"'
done < "$out/results.csv"
check "tuning logged" '[[ $(grep -c "^EPSMC," "$out/tuning.csv") -eq 4 ]]'
check "figures" '[[ -f "$out/fig_table3.png" ]] || ! command -v gnuplot > /dev/null'
check "study figures" '[[ -f "$out/fig_tuning_EPSMC.png" && -f "$out/fig_robustness_max.png" && -f "$out/fig_capacity.png" && -f "$out/fig_errors.png" ]]'
check "conclusion" 'grep -q "^## Conclusion" "$out/report.md"'
echo "$passed passed, $failed failed"
[[ $failed -eq 0 ]]
