#!/usr/bin/env bash
# Runs the two knee-rig walk-throughs (see README.md next to this script) and prints what
# to look for: the passive swing with sealed muscles, and the open-loop flexor fill pulse.
#
# usage: examples/kneerig/run.sh [BUILD_DIR] [OUT_DIR]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
out=${2:-$build/kneerig}
pneumo=$build/engine/cli/pneumo
[[ -x $pneumo ]] || { echo "run.sh: $pneumo not found; build the pneumo target" >&2; exit 1; }
mkdir -p "$out"

# Passive: valves closed, muscles sealed, shank released from 45 deg.
"$pneumo" simulate "$root/models/KneeRig/KneeRigPassive.mo" \
  --vars theta_deg,rig.flexor.p,rig.extensor.p,m_flexor,m_extensor -o "$out/passive.csv"
awk -F, 'NR == 2 { mF = $5; mE = $6 }
  NR > 1 { for (i = 2; i <= 4; ++i) { if (NR == 2 || $i < lo[i]) lo[i] = $i; if (NR == 2 || $i > hi[i]) hi[i] = $i }
           dF = ($5 - mF) / mF; dE = ($6 - mE) / mE; if (dF < 0) dF = -dF; if (dE < 0) dE = -dE
           if (dF > driftF) driftF = dF; if (dE > driftE) driftE = dE; last = $2 }
  END { printf "passive: knee %.1f..%.1f deg (%.1f deg at the end), flexor %.2f..%.2f bar, extensor %.2f..%.2f bar (absolute)\n",
               lo[2], hi[2], last, lo[3] / 1e5, hi[3] / 1e5, lo[4] / 1e5, hi[4] / 1e5
        printf "passive: gas mass drift of the sealed muscles %.1e (flexor), %.1e (extensor), relative\n", driftF, driftE }' \
  "$out/passive.csv"

# Open loop: the flexor valve at 7 V from 0.5 s to 1.5 s, then both closed.
"$pneumo" simulate "$root/models/KneeRig/KneeRigOpenLoop.mo" \
  --vars rig.theta_meas,rig.flexor.p,rig.extensor.p,rig.f_flexor_meas,rig.f_extensor_meas -o "$out/openloop.csv"
awk -F, 'NR > 1 { if ($2 > peak) { peak = $2; tpeak = $1 } last = $2; pF = $3; pE = $4; fF = $5; fE = $6 }
  END { printf "open loop: knee peaks at %.1f deg (t = %.2f s), %.1f deg at 5 s; flexor %.2f bar, extensor %.2f bar; force sensors %.0f N, %.0f N\n",
               peak * 57.29578, tpeak, last * 57.29578, pF / 1e5, pE / 1e5, fF, fE }' "$out/openloop.csv"
echo "results: $out/passive.csv, $out/openloop.csv"
