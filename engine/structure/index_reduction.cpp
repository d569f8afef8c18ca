// Index reduction (index_reduction.h): the passes in order, and the texts of its messages.
#include "engine/structure/index_reduction.h"

#include <utility>

#include "engine/structure/index_reduction_impl.h"

namespace pneumo::structure::index_detail {

IndexReductionResult Reducer::run() {
  buildGraph();
  pantelides();
  sortHighest();
  createChains();
  differentiate();
  guessDerivatives();
  for (const ReducedBlock& block : blocks_) selectStates(block);
  return std::move(result_);
}

bool Reducer::isUnknown(SymbolId s) const {
  return isVarSymbol(s) && varOfSymbol(s) < in_.varInfo.size() &&
         in_.varInfo[varOfSymbol(s)].role == VarRole::Unknown;
}

std::string Reducer::equationText(int eq) const {
  const flat::Equation& e = fm_.equations[eq];
  auto name = [this](SymbolId s) { return fm_.symbolName(s); };
  std::string text = g_.toString(e.lhs, name) + " = " + g_.toString(e.rhs, name);
  if (text.size() > 120) text = text.substr(0, 117) + "...";
  return text;
}

Note Reducer::equationNote(int eq) const {
  const flat::Equation& e = fm_.equations[eq];
  std::string where = e.origin.empty() ? "" : " in " + e.origin;
  if (!e.kind.empty()) where += " (" + e.kind + ")";
  return {e.loc, "equation '" + equationText(eq) + "'" + where};
}

std::string Reducer::names(const std::vector<int>& vars) const {
  std::string out;
  for (std::size_t k = 0; k < vars.size(); ++k) {
    if (k == kMaxListed) {
      out += ", ...";
      break;
    }
    out += (k ? ", " : "") + fm_.variables[vars[k]].name;
  }
  return out;
}

}  // namespace pneumo::structure::index_detail

namespace pneumo::structure {

IndexReductionResult reduceIndex(IndexReductionInput& in) {
  return index_detail::Reducer(in).run();
}

}  // namespace pneumo::structure
