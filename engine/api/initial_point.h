// The consistent point code generation samples the model at (codegen::InitialPoint): the
// simulator's initialisation at the experiment's start time, computed before code generation
// so that codegen needs nothing of the simulator's initialisation.
#pragma once

#include "codegen/codegen.h"
#include "engine/structure/compiled_model.h"

namespace pneumo::api {

// The initialisation's solution with the parameters' default values, at StartTime, with the
// event banks the generated code starts from (pre() and the relations at the start values).
// Never throws: a failure is returned in InitialPoint::failure.
codegen::InitialPoint initialPointForCodegen(const structure::CompiledModel& model);

}  // namespace pneumo::api
