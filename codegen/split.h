// Controller/plant split: a closed-loop model cut into what runs on the rig (the controller
// side) and what the SIL build simulates in place of the hardware (the plant), at the
// boundary between a named plant component and the rest of the model.
#pragma once

#include <string>
#include <vector>

#include "codegen/codegen.h"
#include "engine/flatten/flat_model.h"
#include "engine/structure/compiled_model.h"

namespace pneumo::codegen {

struct SplitModels {
  flat::Model controller, plant;
  // The device channels (top-level names, dots replaced by '_'): the plant's outputs that the
  // controller side reads, and the plant's inputs that it writes.
  std::vector<std::string> measured, commanded;
};

// Splits a flat model. The plant is every variable under `plant.` (a component of the top
// level); the controller side is everything else: the component `controller` (checked to exist
// outside the plant) with what the top level computes around it (reference, allocation).
// Equations that mix both sides go to the controller side; the plant variables they read
// become the controller's inputs (and the plant's outputs), the plant's input connectors they
// define become the controller's outputs (and the plant's inputs). Parameters either side
// uses are copied with their bindings. Throws lang::ModelError naming what is wrong.
SplitModels splitModel(const flat::Model& model, const std::string& controller,
                       const std::string& plant);

// Generates DIR/controller (NAME_controller: the rig's real-time build, its device channels
// the measured and commanded signals), DIR/plant (NAME_plant) and DIR/NAME_cosim.cpp with a
// CMakeLists.txt: the SIL build stepping both in lockstep (plant first, then the controller on
// the plant's new outputs, its commands held by the plant over the next step).
// initialPointOf gives each part's consistent point (generate). The model is cut as flattened,
// before any index reduction (what structure::compileStructure leaves in its
// beforeIndexReduction, else the compiled model's flat model), and each part compiled on its own.
Result generateSplit(const flat::Model& asFlattened, const Options& options,
                     const std::string& directory, const InitialPointFn& initialPointOf);

}  // namespace pneumo::codegen
