#!/usr/bin/env bash
# Cost of a user function in the residual: the same 200-state chain written once with a user
# function (a regularised square-root flow law with a branch and a protected variable) and once
# with the expression written out, simulated for 10 s; prints the median solve times and their
# ratio (the issue's target: at most 1.5). Builds nothing itself.
#
# usage: bench/run_functions.sh [BUILD_DIR] [--repeats N] [--states N]
#   BUILD_DIR     CMake build directory (default: build)
#   --repeats N   runs per model, the median is reported (default: 5)
#   --states N    states in the chain (default: 200)
# Environment: PNEUMO overrides the pneumo binary (default: BUILD_DIR/engine/cli/pneumo).
# Exit status: 0 ok (whether or not the target is met), 1 a program is missing or failed.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# field, solve_of, median.
source "$root/bench/common.sh"
build=build
repeats=5
states=200
die() {
  echo "run_functions.sh: $*" >&2
  exit 1
}
while [[ $# -gt 0 ]]; do
  case $1 in
    --repeats) repeats=${2:?--repeats needs a value}; shift ;;
    --states) states=${2:?--states needs a value}; shift ;;
    -h | --help) awk 'NR >= 7 && NR <= 11 { sub(/^# ?/, ""); print }' "$0"; exit 0 ;;
    -*) die "unknown option '$1' (see --help)" ;;
    *) build=$1 ;;
  esac
  shift
done
[[ $repeats =~ ^[1-9][0-9]*$ ]] || die "--repeats must be a positive integer"
[[ $states =~ ^[1-9][0-9]*$ ]] || die "--states must be a positive integer"
pneumo=${PNEUMO:-$build/engine/cli/pneumo}
[[ -x $pneumo ]] || die "no pneumo binary at $pneumo (build it, or set PNEUMO)"
work=$(mktemp -d "${TMPDIR:-/tmp}/pneumo_functions.XXXXXX")
trap 'rm -rf "$work"' EXIT

# The chain: der(x[i]) = q(x[i-1] - x[i]) - q(x[i] - x[i+1]), q(d) = sign(d) sqrt(|d| + eps) - ...
# written as a function call (kind=call) or with q written out (kind=inline).
write_model() {
  local kind=$1 file=$2
  {
    echo "model Chain"
    echo "  function q"
    echo "    input Real d;"
    echo "    input Real eps = 1e-3;"
    echo "    output Real f;"
    echo "  protected"
    echo "    Real a;"
    echo "  algorithm"
    echo "    a := sqrt(abs(d) + eps) - sqrt(eps);"
    echo "    if d > 0 then"
    echo "      f := a;"
    echo "    else"
    echo "      f := -a;"
    echo "    end if;"
    echo "  end q;"
    for ((i = 1; i <= states; i++)); do echo "  Real x$i(start = $((i % 7)), fixed = true);"; done
    echo "equation"
    for ((i = 1; i <= states; i++)); do
      local left="0" right="0"
      ((i > 1)) && left="x$((i - 1)) - x$i"
      ((i < states)) && right="x$i - x$((i + 1))"
      if [[ $kind == call ]]; then
        echo "  der(x$i) = q($left) - q($right);"
      else
        local ql="(if ($left) > 0 then 1 else -1)*(sqrt(abs($left) + 1e-3) - sqrt(1e-3))"
        local qr="(if ($right) > 0 then 1 else -1)*(sqrt(abs($right) + 1e-3) - sqrt(1e-3))"
        echo "  der(x$i) = noEvent($ql) - noEvent($qr);"
      fi
    done
    echo "end Chain;"
  } >"$file"
}

solve_ms() {
  local model=$1 times=()
  for ((r = 0; r < repeats; r++)); do
    "$pneumo" simulate "$model" --stop 10 --interval 0.01 -o "$work/out.csv" --stats \
      2>"$work/stderr.txt" >/dev/null || die "pneumo failed on $model: $(cat "$work/stderr.txt")"
    local line
    line=$(grep '^stats:' "$work/stderr.txt") || die "pneumo printed no 'stats:' line"
    times+=("$(solve_of "$line")")
  done
  median "${times[@]}"
}

write_model call "$work/call.mo"
write_model inline "$work/inline.mo"
call_ms=$(solve_ms "$work/call.mo")
inline_ms=$(solve_ms "$work/inline.mo")
printf 'pneumo simulate CHAIN --stop 10 --interval 0.01 --stats, %s states, median of %s\n' \
  "$states" "$repeats"
printf 'function call:    %s ms\n' "$call_ms"
printf 'written inline:   %s ms\n' "$inline_ms"
awk -v c="$call_ms" -v i="$inline_ms" 'BEGIN {
  r = c / i
  printf "ratio call/inline: %.3f (target <= 1.5: %s)\n", r, r <= 1.5 ? "met" : "NOT met" }'
