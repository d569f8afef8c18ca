#!/usr/bin/env bash
# ns per step() of generated code (median and max over N steps, each timed on its own):
#   - the knee rig's controller alone (bench/models/KneeController.mo: reference, EPSMC at
#     1 kHz, allocation; the part of models/KneeRig/KneeRigEPSMC.mo that runs on the rig),
#     against a hand-written C++ step of the same equations (bench/codegen/
#     knee_controller_handwritten.cpp), as a ratio; both see the same synthetic measurement
#     and their output checksums must agree;
#   - controller plus plant (models/KneeRig/KneeRigEPSMC.mo, BDF2 at 1 ms, 3 Newton
#     iterations), with 1 and with 4 integration substeps per step.
# One period = set the inputs, step(), read the variables. Everything built with c++ -O2.
#
# usage: bench/run_codegen.sh [BUILD_DIR] [--steps N] [--plant-steps N]
#   BUILD_DIR        CMake build directory with engine/cli/pneumo (default: build)
#   --steps N        steps of the controller runs (default 1000000)
#   --plant-steps N  steps of the controller + plant runs (default 1000000)
# Exit status: 0 ok, 1 a program is missing or failed, 3 the checksums disagree.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$root/build
steps=1000000
plant_steps=1000000
while (($#)); do
  case $1 in
    --steps) steps=$2; shift 2 ;;
    --plant-steps) plant_steps=$2; shift 2 ;;
    -*) echo "run_codegen.sh: unknown option $1" >&2; exit 1 ;;
    *) build=$1; shift ;;
  esac
done
build=$(cd "$build" && pwd)
pneumo=$build/engine/cli/pneumo
[[ -x $pneumo ]] || { echo "run_codegen.sh: $pneumo not found; build the pneumo target" >&2; exit 1; }
cxx=${CXX:-c++}
work=$build/bench-codegen
mkdir -p "$work"

# Generates a model and links the timing harness against it: gen_and_build NAME MODEL.
gen_and_build() {
  local name=$1 model=$2 dir=$work/$1
  "$pneumo" codegen "$model" --step 1e-3 -o "$dir" > /dev/null
  "$cxx" -std=c++20 -O2 -Wall -Wextra -I "$dir" "$dir/${name}_model.cpp" \
    "$root/bench/codegen/step_timing.cpp" -DMODEL_NS="$name" "-DMODEL_HEADER=\"${name}_model.h\"" \
    -o "$dir/timing"
}
gen_and_build controller "$root/bench/models/KneeController.mo"
gen_and_build kneeepsmc "$root/models/KneeRig/KneeRigEPSMC.mo"
"$cxx" -std=c++20 -O2 -Wall -Wextra "$root/bench/codegen/knee_controller_handwritten.cpp" \
  -o "$work/handwritten"

field() { sed -E "s/.*$2=([^ ]+).*/\1/" <<< "$1"; }
gen=$("$work/controller/timing" "$steps")
hand=$("$work/handwritten" "$steps")
full1=$("$work/kneeepsmc/timing" "$plant_steps" 1)
full4=$("$work/kneeepsmc/timing" "$plant_steps" 4)

printf '%-44s %10s %12s %8s\n' case median_ns max_ns steps
printf '%-44s %10s %12s %8s\n' "controller, generated" "$(field "$gen" median_ns)" "$(field "$gen" max_ns)" "$steps"
printf '%-44s %10s %12s %8s\n' "controller, hand-written" "$(field "$hand" median_ns)" "$(field "$hand" max_ns)" "$steps"
printf '%-44s %10s %12s %8s\n' "controller + plant, generated, 1 substep" "$(field "$full1" median_ns)" "$(field "$full1" max_ns)" "$plant_steps"
printf '%-44s %10s %12s %8s\n' "controller + plant, generated, 4 substeps" "$(field "$full4" median_ns)" "$(field "$full4" max_ns)" "$plant_steps"
awk -v g="$(field "$gen" median_ns)" -v h="$(field "$hand" median_ns)" \
  'BEGIN { printf "controller generated/hand-written (medians): %.2f\n", g / h }'
echo "unconverged steps (controller + plant): $(field "$full1" unconverged) at 1 substep, $(field "$full4" unconverged) at 4"
# The two controllers computed the same outputs.
awk -v a="$(field "$gen" checksum)" -v b="$(field "$hand" checksum)" 'BEGIN {
  d = a - b; if (d < 0) d = -d; s = a < 0 ? -a : a
  printf "output checksums: generated %.15g, hand-written %.15g\n", a, b
  exit (d <= 1e-9 * s) ? 0 : 3 }'
