#!/usr/bin/env bash
# pneumo optimize at 50, 100 and 200 mesh intervals (Radau IIA, 3 points per interval): Ipopt
# iterations, total wall time, and the CPU time per iteration split into the model functions
# (objective, constraints, Jacobian, Hessian: pneumo's tapes) and Ipopt's own work (linear
# algebra with MUMPS, line search). CPU times are those of the solving thread, so they hold on a
# loaded machine; wall times do not. Above 50 intervals pneumo first solves on 50 (mesh
# continuation); the per-iteration columns are the final solve's, total_cpu_ms includes both.
#
# usage: bench/run_optim.sh [BUILD_DIR] [MODEL.mo ...]
#   default models: the knee flexion with the least air (models/KneeRig/KneeFlexMinAir.mo) and
#   the Bryson-Denham benchmark (examples/optim/BrysonDenham.mo)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
shift || true
pneumo=$build/engine/cli/pneumo
[[ -x $pneumo ]] || { echo "run_optim.sh: $pneumo not found; build the pneumo target" >&2; exit 1; }
models=("$@")
if [[ ${#models[@]} -eq 0 ]]; then
  models=("$root/models/KneeRig/KneeFlexMinAir.mo" "$root/examples/optim/BrysonDenham.mo")
fi
intervals=${PNEUMO_OPTIM_INTERVALS:-"50 100 200"}
printf '%-16s %9s %9s %6s %12s %10s %10s %12s %12s %12s %13s %8s %14s\n' problem intervals variables iters \
  coarse_iters wall_ms cpu_ms cpu_ms_iter func_ms_iter ipopt_ms_iter total_cpu_ms func_pct objective
for model in "${models[@]}"; do
  name=$(basename "$model" .mo)
  for n in $intervals; do
    out=$("$pneumo" optimize "$model" --intervals "$n" --ipopt print_level=0 2>&1) || {
      printf '%-16s %9s failed: %s\n' "$name" "$n" "$(grep -m1 'error' <<<"$out" | cut -c1-120)"
      continue
    }
    awk -v name="$name" -v n="$n" '
      /^  NLP:/ { vars = $2 }
      /^  Ipopt:/ { for (i = 1; i <= NF; i++) if ($i == "iterations") iters = $(i - 1) }
      /^  time:/ {
        for (i = 1; i <= NF; i++) {
          if ($i == "solve") wall = $(i + 1)
          if ($i == "wall,") cpu = $(i + 1)
          if ($i == "functions" && $(i + 1) != "") func = $(i + 1)
        }
      }
      /^  with the coarse solve:/ { total = $(NF - 4); coarse = $5 - iters }
      /^objective = / { obj = $3 }
      END {
        it = iters > 0 ? iters : 1
        if (total == "") total = cpu
        printf "%-16s %9d %9d %6d %12d %10.0f %10.0f %12.2f %12.3f %12.2f %13.0f %7.1f%% %14.8g\n",
          name, n, vars, iters, coarse, wall, cpu, cpu / it, func / it, (cpu - func) / it, total, 100 * func / cpu, obj
      }' <<<"$out"
  done
done
