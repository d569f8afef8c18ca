// Private to engine/structure: what its passes (the compiler, index reduction and the
// initialisation problem) share: the flat-model symbols, error types and expression handles
// they name unqualified, and how many items one of their messages lists.
#pragma once

#include <cstddef>

#include "engine/flatten/flat_model.h"
#include "engine/lang/diagnostics.h"
#include "engine/sym/expr.h"

namespace pneumo::structure {

using flat::derSymbol;
using flat::isDerSymbol;
using flat::isVarSymbol;
using flat::kTimeSymbol;
using flat::valueSymbol;
using flat::varOfSymbol;
using lang::ModelError;
using lang::Note;
using sym::Ex;
using sym::SymbolId;

// At most this many equations or variables are listed in one message.
constexpr std::size_t kMaxListed = 12;

}  // namespace pneumo::structure
