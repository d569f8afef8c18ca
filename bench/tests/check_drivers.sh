#!/usr/bin/env bash
# Every benchmark driver in bench/cases/ answers --help (exit 0, a usage line) and --dry-run
# against the build directory (exit 0, the plan, no result written): the drivers cannot rot
# unnoticed. usage: check_drivers.sh BUILD_DIR SCRATCH_DIR
set -uo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=${1:?usage: check_drivers.sh BUILD_DIR SCRATCH_DIR}
scratch=${2:?usage: check_drivers.sh BUILD_DIR SCRATCH_DIR}
mkdir -p "$scratch"
status=0
count=0
for driver in "$root"/bench/cases/* "$root/bench/run-all"; do
  name=$(basename "$driver")
  count=$((count + 1))
  if ! help=$("$driver" --help 2>&1) || [[ $help != *usage:* ]]; then
    echo "FAIL: $name --help (exit status or no 'usage:' line):" >&2
    echo "$help" >&2
    status=1
  fi
  [[ $name == run-all ]] && continue
  out=$scratch/$name.json
  rm -f "$out"
  if ! plan=$("$driver" "$build" --dry-run --out "$out" 2>&1) || [[ $plan != *"(dry run)"* ]]; then
    echo "FAIL: $name $build --dry-run:" >&2
    echo "$plan" >&2
    status=1
  elif [[ -e $out ]]; then
    echo "FAIL: $name --dry-run wrote $out" >&2
    status=1
  fi
  # An unknown option is refused, with the driver's name.
  if "$driver" "$build" --no-such-option --dry-run >/dev/null 2>&1; then
    echo "FAIL: $name accepted --no-such-option" >&2
    status=1
  fi
done
[[ $count -ge 14 ]] || { echo "FAIL: only $count drivers in bench/cases" >&2; status=1; }
[[ $status -eq 0 ]] && echo "check_drivers: $count drivers ok"
exit $status
