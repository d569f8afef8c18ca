// Stand-in for the generated NAME_model.h, so that codegen/templates/ compile on their own.
#pragma once

#define PNEUMO_STAND_IN_NAMESPACE TEMPLATE_NAME
#include "stand_in_model.inc"
#undef PNEUMO_STAND_IN_NAMESPACE

// The FMU template's list placeholders, as the generator fills them for one Real variable.
#define TEMPLATE_REFS {0, 0},
#define TEMPLATE_TYPES 'R',
