#!/usr/bin/env bash
# ns per step() of generated code against hand-written C++ of the same equations, as ratios:
#   - the knee rig's controller alone (bench/models/KneeController.mo: reference, EPSMC at
#     1 kHz, allocation; the part of models/KneeRig/KneeRigEPSMC.mo that runs on the rig),
#     against bench/codegen/knee_controller_handwritten.cpp; both see the same synthetic
#     measurement and their output checksums must agree;
#   - controller plus plant (models/KneeRig/KneeRigEPSMC.mo, 1 ms step, with 1 and with 4
#     integration substeps) against bench/codegen/knee_rig_handwritten_step.cpp (the plant as a
#     12-state ODE with its analytic Jacobian, integrated by runtime/fixed_step.h with the options
#     the generated Model sets, read from its source); both must give the same knee angle over the
#     model's 20 s (largest difference at most 1e-8 rad);
#   - the generated controller's output(k), computed in step(), must be the value variables()
#     gives after every step of 20 s.
# One period = set the inputs, step(), read the outputs (the generated controller also once with
# variables(), every variable, as the rig's loop reads them). Each program times every period on
# its own (median, max; timer overhead included) and then up to 200000 more in blocks of 100
# (block: the median block's time per period, timer overhead spread over the block; the ratios
# use it). Everything built with c++ -O2.
#
# usage: bench/run_codegen.sh [BUILD_DIR] [--steps N] [--plant-steps N]
#   BUILD_DIR        CMake build directory with engine/cli/pneumo (default: build)
#   --steps N        steps of the controller runs (default 1000000)
#   --plant-steps N  steps of the controller + plant runs (default 300000)
# Exit status: 0 ok, 1 a program is missing or failed, 3 the results disagree.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$root/build
steps=1000000
plant_steps=300000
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
flags=(-std=c++20 -O2 -Wall -Wextra -I "$root/bench/codegen")
work=$build/bench-codegen
mkdir -p "$work"

# Generates a model and links the timing harness against it: gen_and_build NAME MODEL.
gen_and_build() {
  local name=$1 model=$2 dir=$work/$1
  "$pneumo" codegen "$model" --step 1e-3 -o "$dir" > /dev/null
  "$cxx" "${flags[@]}" -I "$dir" "$dir/${name}_model.cpp" \
    "$root/bench/codegen/step_timing.cpp" -DMODEL_NS="$name" "-DMODEL_HEADER=\"${name}_model.h\"" \
    -o "$dir/timing"
}
gen_and_build controller "$root/bench/models/KneeController.mo"
gen_and_build kneeepsmc "$root/models/KneeRig/KneeRigEPSMC.mo"
"$cxx" "${flags[@]}" "$root/bench/codegen/knee_controller_handwritten.cpp" -o "$work/handwritten"
# The hand-written rig integrates with the generated Model's integrator options.
grep -E '^  stepper_\.options\.[A-Za-z]+ = [^;]+;$' "$work/kneeepsmc/kneeepsmc_model.cpp" |
  sed 's/stepper_\.options/options/' > "$work/step_options.inc"
"$cxx" "${flags[@]}" -I "$root" -I "$root/bench/handwritten" \
  "-DSTEP_OPTIONS_FILE=\"$work/step_options.inc\"" \
  "$root/bench/codegen/knee_rig_handwritten_step.cpp" -o "$work/rig_handwritten"

field() { sed -E "s/.*$2=([^ ]+).*/\1/" <<< "$1"; }
gen=$("$work/controller/timing" "$steps")
genvars=$("$work/controller/timing" "$steps" 1 --variables)
hand=$("$work/handwritten" "$steps")
full1=$("$work/kneeepsmc/timing" "$plant_steps" 1)
full4=$("$work/kneeepsmc/timing" "$plant_steps" 4)
rig1=$("$work/rig_handwritten" "$plant_steps" 1)
rig4=$("$work/rig_handwritten" "$plant_steps" 4)

row() { printf '%-50s %10s %10s %12s %8s\n' "$1" "$(field "$2" median_ns)" "$(field "$2" block_ns)" \
  "$(field "$2" max_ns)" "$3"; }
printf '%-50s %10s %10s %12s %8s\n' case median_ns block_ns max_ns steps
row "controller, generated" "$gen" "$steps"
row "controller, generated, + variables()" "$genvars" "$steps"
row "controller, hand-written" "$hand" "$steps"
row "controller + plant, generated, 1 substep" "$full1" "$plant_steps"
row "controller + plant, generated, 4 substeps" "$full4" "$plant_steps"
row "controller + plant, hand-written, 1 substep" "$rig1" "$plant_steps"
row "controller + plant, hand-written, 4 substeps" "$rig4" "$plant_steps"
ratio() {
  awk -v what="$1" -v gb="$(field "$2" block_ns)" -v hb="$(field "$3" block_ns)" \
    -v gm="$(field "$2" median_ns)" -v hm="$(field "$3" median_ns)" \
    'BEGIN { printf "%s generated/hand-written: %.2f (block), %.2f (medians)\n", what, gb / hb, gm / hm }'
}
ratio "controller" "$gen" "$hand"
ratio "controller + plant, 1 substep," "$full1" "$rig1"
ratio "controller + plant, 4 substeps," "$full4" "$rig4"
echo "integrator options of both rigs: $(tr -s ' \n' ' ' < "$work/step_options.inc")"
echo "unconverged steps (controller + plant): generated $(field "$full1" unconverged) at 1 substep," \
  "$(field "$full4" unconverged) at 4; hand-written $(field "$rig1" unconverged), $(field "$rig4" unconverged)"

status=0
# The generated controller's output(k) is what variables() gives (checked after every step).
"$work/controller/timing" 20000 1 --record u_flexor "$work/u_flexor_generated.txt" ||
  { echo "controller: output() and variables() disagree" >&2; status=3; }
# The two controllers computed the same outputs.
awk -v a="$(field "$gen" checksum)" -v b="$(field "$hand" checksum)" 'BEGIN {
  d = a - b; if (d < 0) d = -d; s = a < 0 ? -a : a
  printf "controller output checksums: generated %.15g, hand-written %.15g\n", a, b
  exit (d <= 1e-9 * s) ? 0 : 3 }' || status=3
# The two rigs gave the same knee angle at every step of the model's 20 s.
for m in 1 4; do
  "$work/kneeepsmc/timing" 20000 "$m" --record rig.shank.phi "$work/angle_generated_$m.txt" > /dev/null
  "$work/rig_handwritten" 20000 "$m" --record "$work/angle_handwritten_$m.txt" > /dev/null
  paste "$work/angle_generated_$m.txt" "$work/angle_handwritten_$m.txt" | awk -v m="$m" '
    { d = $1 - $2; if (d < 0) d = -d; if (d > worst || d != d) { worst = d; at = NR } }
    END { printf "knee angle over 20 s, %d substep(s): largest difference generated - hand-written %.3g rad (step %d; tolerance 1e-8)\n", m, worst, at
          exit (NR == 20000 && worst <= 1e-8) ? 0 : 3 }' || status=3
done
exit $status
