#!/bin/bash
# Layering check: no stage of the pipeline includes a header of a later stage.
#
#   check_layering.sh SOURCE_DIR     check the tree, one line per back-include; exit 1 if any
#   check_layering.sh --self-test    check that planted back-includes are found
#
# The stages and what each may include (besides its own headers). A stage may include
# the stages of a lower rank; stages of one rank are independent of each other.
#
#   rank 0  runtime            the fixed-step kernels and rig I/O shipped with generated code:
#                              includes nothing from engine/ or codegen/
#   rank 1  engine/lang        sources, lexer, parser, AST
#           engine/sym         expression graph, derivatives, evaluation tapes (uses runtime's
#                              tape operations)
#   rank 2  engine/flatten     instantiation and flattening (builds sym expressions from lang)
#   rank 3  engine/structure   matching, index reduction, BLT, tearing, units, the compiled model
#   rank 4  engine/sim         IDA simulation, initialisation
#   rank 5  engine/optim       collocation and Ipopt
#           codegen            fixed-step C++ and FMU generation (uses sim's compiled DAE, its
#                              parameter values and native tapes; the consistent initial point
#                              comes from its caller, computed before it: it never initialises,
#                              so it may not include engine/sim/initialization.h)
#   rank 6  engine/control     linearisation, frequency response, parameter estimation
#           engine/regress     reference results (the MA's layout) and the comparison criterion
#   rank 7  engine/api         the public C++ API (include/pneumo/*.h) and the pipeline under it
#                              (load, parse, flatten: engine/api/pipeline.h)
#   rank 8  engine/cli         the pneumo command line: a user of the public API only, so it
#                              includes no stage at all (only pneumo/... and its own headers)
#
#   include/pneumo             the public headers: they include no stage either (nothing of
#                              the engine shows through the API)
#
# Only includes of these stages are checked (system and library headers are not), in the
# C++ sources and headers under engine/, codegen/, runtime/ and include/.
set -u

# The stage of a path relative to the source root (engine/<name>, codegen or runtime) and
# its rank, into $stage and $rank (both empty for a path outside the stages).
classify() {
  case "$1" in
    engine/*/*) stage=${1#engine/}; stage="engine/${stage%%/*}" ;;
    codegen/*) stage=codegen ;;
    runtime/*) stage=runtime ;;
    include/*) stage=include/pneumo ;;
    *) stage="" ;;
  esac
  case "$stage" in
    runtime) rank=0 ;;
    engine/lang | engine/sym) rank=1 ;;
    engine/flatten) rank=2 ;;
    engine/structure) rank=3 ;;
    engine/sim) rank=4 ;;
    engine/optim | codegen) rank=5 ;;
    engine/control | engine/regress) rank=6 ;;
    engine/api) rank=7 ;;
    engine/cli) rank=8 ;;
    include/pneumo) rank=9 ;;
    *) rank="" ;;
  esac
}

# Print every back-include under $1 as "file:line: error: ..."; return the count (capped).
check_tree() {
  local root=$1 count=0 file rel from from_rank line inc to to_rank stage rank
  while IFS= read -r file; do
    rel=${file#"$root"/}
    classify "$rel"
    from=$stage from_rank=$rank
    [ -n "$from_rank" ] || continue
    while IFS=: read -r line inc; do
      inc=${inc#*include}
      inc=${inc//[[:space:]]/}
      inc=${inc#[\"<]}
      inc=${inc%%[\">]*}
      classify "$inc"
      to=$stage to_rank=$rank
      [ -n "$to_rank" ] || continue
      [ "$to" = "$from" ] && continue
      if [ "$from" = codegen ] && [ "$inc" = engine/sim/initialization.h ]; then
        echo "$rel:$line: error: codegen includes $inc; code generation does not initialise" \
             "the model: its caller passes the consistent point (codegen::InitialPoint)"
        count=$((count + 1))
      elif [ "$from" = engine/cli ] || [ "$from" = include/pneumo ]; then
        echo "$rel:$line: error: $from includes $inc of $to;" \
             "the command line and the public headers use only the public API (pneumo/...)"
        count=$((count + 1))
      elif [ "$to_rank" -ge "$from_rank" ]; then
        echo "$rel:$line: error: $from (rank $from_rank) includes $inc of $to (rank $to_rank);" \
             "a stage may include only earlier stages (see tests/layering/check_layering.sh)"
        count=$((count + 1))
      fi
    done < <(grep -n -E '^[[:space:]]*#[[:space:]]*include[[:space:]]*["<](engine/|codegen/|runtime/)' "$file")
  done < <(find "$root/engine" "$root/codegen" "$root/runtime" "$root/include" -type f \
             \( -name '*.h' -o -name '*.hpp' -o -name '*.cpp' -o -name '*.cc' -o -name '*.c' \) \
             2>/dev/null | sort)
  [ "$count" -gt 100 ] && count=100
  return "$count"
}

self_test_dir=""
self_test() {
  self_test_dir=$(mktemp -d) || exit 2
  trap 'rm -rf "$self_test_dir"' EXIT
  local tmp=$self_test_dir
  mkdir -p "$tmp/engine/sym" "$tmp/engine/structure" "$tmp/engine/sim" "$tmp/engine/optim" \
           "$tmp/engine/api" "$tmp/engine/cli" "$tmp/codegen" "$tmp/runtime" "$tmp/include/pneumo"
  # Allowed: earlier stages, own stage, system headers, runtime from anywhere.
  printf '#include "engine/sym/expr.h"\n#include <vector>\n' > "$tmp/engine/structure/ok.h"
  printf '#include "engine/structure/ok.h"\n#include "runtime/r.h"\n' > "$tmp/engine/sim/ok.cpp"
  printf '#include "engine/optim/o.h"\n#include "codegen/c.h"\n' > "$tmp/engine/api/ok.cpp"
  printf '#include "pneumo/model.h"\n#include "engine/cli/commands.h"\n' > "$tmp/engine/cli/ok.cpp"
  printf '#include "pneumo/errors.h"\n' > "$tmp/include/pneumo/ok.h"
  # Back-includes: a later stage, a stage of the same rank, engine/ from runtime, the command
  # line past the public API, an engine header in a public one.
  printf '#include <cmath>\n#include "engine/structure/compiled_model.h"\n' > "$tmp/engine/sym/bad.h"
  printf '  #  include "codegen/codegen.h"\n' > "$tmp/engine/optim/bad.cpp"
  printf '#include <engine/sym/tape.h>\n' > "$tmp/runtime/bad.h"
  printf '#include "pneumo/model.h"\n#include "engine/sim/simulate.h"\n' > "$tmp/engine/cli/bad.cpp"
  printf '#include "engine/api/pipeline.h"\n' > "$tmp/include/pneumo/bad.h"
  printf '#include "engine/sim/simulate.h"\n#include "engine/sim/initialization.h"\n' > "$tmp/codegen/bad.cpp"
  local out
  out=$(check_tree "$tmp")
  local n=$?
  echo "$out"
  if [ "$n" -ne 6 ]; then
    echo "self-test: expected 6 back-includes, found $n" >&2
    exit 1
  fi
  for want in "engine/sym/bad.h:2:" "engine/optim/bad.cpp:1:" "runtime/bad.h:1:" \
              "engine/cli/bad.cpp:2:" "include/pneumo/bad.h:1:" "codegen/bad.cpp:2:"; do
    if ! grep -qF "$want" <<< "$out"; then
      echo "self-test: the back-include at $want was not reported" >&2
      exit 1
    fi
  done
  echo "self-test: the six planted back-includes are reported"
}

case "${1:-}" in
  --self-test) self_test ;;
  "" | -h | --help) sed -n '2,6p' "$0"; exit 2 ;;
  *)
    [ -d "$1/engine" ] || { echo "check_layering.sh: $1 has no engine/ folder" >&2; exit 2; }
    check_tree "$1"
    n=$?
    if [ "$n" -gt 0 ]; then
      echo "$n back-include(s)" >&2
      exit 1
    fi
    echo "layering: no stage includes a later one"
    ;;
esac
