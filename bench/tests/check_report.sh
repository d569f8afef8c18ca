#!/usr/bin/env bash
# Checks the benchmark reporting: JSON results written through bench/common.sh
# (bench/tests/fake_driver), the fixture results of bench/tests/fixture/, and the page
# tools/perf-report writes from them. usage: check_report.sh SCRATCH_DIR
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
scratch=${1:?usage: check_report.sh SCRATCH_DIR}
rm -rf "$scratch"
mkdir -p "$scratch/results"
fail() { echo "check_report: FAIL: $*" >&2; exit 1; }
expect() { grep -qF -- "$2" "$1" || fail "$1 lacks: $2"; }

# A driver's JSON: numbers as numbers, "-" as null, the command without --out, machine facts.
"$root/bench/tests/fake_driver" "$scratch" --quick --out "$scratch/results/fake-case.json" >"$scratch/section.md"
python3 - "$scratch/results/fake-case.json" <<'PY' || fail "fake-case.json is not what the driver reported"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["case"] == "fake-case" and r["topic"] == "simulation" and r["status"] == "ok", r
assert r["command"].startswith("bench/cases/fake-case ") and "--out" not in r["command"], r["command"]
assert r["quick"] == 1 and r["machine"]["nproc"] >= 1 and "load_start" in r["machine"], r
rows = r["tables"]["cases"]
assert rows[0] == {"case": "tank", "pn_ms": 1.5, "hw_ms": 3, "sim_x": 0.5, "counts": "104/154/36",
                   "missing": None}, rows[0]
assert list(rows[1]) == ["case", "pn_ms", "hw_ms", "sim_x", "counts", "missing"], rows[1]
assert r["ratios"] == [{"name": "tank: pneumo / hand-written", "value": 0.5, "baseline": "hand-written"}]
assert r["notes"] == ["Median of 1 runs."], r["notes"]
PY
expect "$scratch/section.md" "| tank | 1.5 | 3 | 0.5 | 104/154/36 | - |"
# A skipped case says why, and its status.
"$root/bench/tests/fake_driver" "$scratch" --skip --out "$scratch/results/skipped.json" >/dev/null 2>&1
python3 -c 'import json, sys; r = json.load(open(sys.argv[1])); assert r["status"] == "skipped" and "not installed" in r["notes"][0], r' \
  "$scratch/results/skipped.json" || fail "the skipped result"
# --dry-run writes nothing.
"$root/bench/tests/fake_driver" "$scratch" --dry-run --out "$scratch/dry.json" | grep "(dry run)" >/dev/null || fail "dry run"
[[ ! -e $scratch/dry.json ]] || fail "--dry-run wrote a result"

# The page from the fixture and the fake results: topics in order, commands, ratios, load.
cp "$root"/bench/tests/fixture/*.json "$scratch/results/"
page=$scratch/PERFORMANCE.md
python3 "$root/tools/perf-report" --results "$scratch/results" -o "$page"
expect "$page" "# Performance"
expect "$page" "do not edit by hand"
expect "$page" "| fixture-peers | tank: scipy/BDF / pneumo at equal accuracy (solve) | 44.2 | pneumo at rtol 1e-6 |"
expect "$page" "| fake-case | tank: pneumo / hand-written | 0.5 | hand-written |"
expect "$page" "bench/cases/fixture-peers build --repeats 3"
expect "$page" "load average 1.2 at the start, 1.6 at the end"
expect "$page" "**Status: skipped.**"
expect "$page" "- skipped: the peer 'nothing' is not installed"
expect "$page" "**Quick mode: a check that the driver runs, not figures to quote.**"
expect "$page" "| tool | rtol | solve_ms | error |"
expect "$page" "| scipy/BDF | 1e-06 | 110.5 | 2.1e-06 |"
# Topic order: simulation before peers before scaling.
order=$(grep -n '^## ' "$page" | cut -d: -f2- | tr '\n' '|')
[[ $order == *"Simulation against"*"Against peers"*"Scaling"* ]] || fail "topic order: $order"
# No results: a clear error, exit 1, the old page untouched.
mkdir -p "$scratch/empty"
cp "$page" "$scratch/before.md"
if python3 "$root/tools/perf-report" --results "$scratch/empty" -o "$page" 2>"$scratch/err.txt"; then
  fail "perf-report accepted an empty results directory"
fi
expect "$scratch/err.txt" "perf-report: error: no *.json results in"
cmp -s "$page" "$scratch/before.md" || fail "perf-report changed the page on an error"
echo "check_report: ok"
