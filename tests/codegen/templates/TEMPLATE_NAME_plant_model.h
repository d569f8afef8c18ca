// Stand-in for the generated NAME_plant_model.h, so that codegen/templates/ compile on their own.
#pragma once

#define PNEUMO_STAND_IN_NAMESPACE TEMPLATE_NAME_plant
#include "stand_in_model.inc"
#undef PNEUMO_STAND_IN_NAMESPACE
