// The structure stage's Compiler, private to engine/structure/: the state shared
// by its passes over a flat model, which live in one file per part (listed at
// the declarations below). The public entry is compileStructure() in compiled_model.h.
#pragma once

#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "engine/lang/diagnostics.h"
#include "engine/structure/blt.h"
#include "engine/structure/compiled_model.h"
#include "engine/structure/index_reduction.h"
#include "engine/structure/matching.h"
#include "engine/structure/pass_names.h"
#include "engine/structure/tearing.h"

namespace pneumo::structure {

namespace detail {

class Compiler {
 public:
  // beforeIndexReduction, when not null, receives a copy of the flat model before index
  // reduction changes it (compileStructure).
  Compiler(flat::Model model, std::shared_ptr<const flat::Model>* beforeIndexReduction)
      : beforeIndexReduction_(beforeIndexReduction) {
    cm_.flat = std::move(model);
  }

  // The passes in order; the compiled model without its initialisation problem.
  CompiledModel run();

 private:
  // --- Variables, residuals, balance and aliases (compile.cpp)
  flat::Model& fm() { return cm_.flat; }
  sym::Graph& g() { return cm_.flat.graph; }
  std::string equationText(int eq);
  std::string equationWhere(int eq);
  Note equationNote(int eq) {
    return {fm().equations[eq].loc, "equation '" + equationText(eq) + "'" + equationWhere(eq)};
  }
  Note variableNote(int var);
  void classifyVariables();
  bool isUnknownSymbol(SymbolId s) const;
  bool followsTimeOrEvents(SymbolId s) const;
  bool valueFollowsTimeOrEvents(Ex e);
  void buildResiduals();
  Incidence fullIncidence();
  template <typename F>
  void listInto(std::vector<Note>& notes, const std::vector<int>& items, F note) {
    for (std::size_t k = 0; k < items.size() && k < kMaxListed; ++k)
      notes.push_back(note(items[k]));
    if (items.size() > kMaxListed)
      notes.push_back({{}, "... and " + std::to_string(items.size() - kMaxListed) + " more"});
  }
  void checkBalance();
  std::pair<int, double> findAlias(int var);
  void eliminateAliases();

  // --- Matching, index reduction, BLT ordering, tearing and explicit solving (compile_blt.cpp)
  Incidence matchingProblem();
  void runIndexReduction(const Matching& m);
  void matchAndSort();
  bool eliminateInner(const TornBlock& torn, std::span<const Ex> blockResiduals,
                      std::unordered_map<SymbolId, Ex>& solved);
  std::vector<char> blocksTheStatesNeed(const Incidence& inc, const std::vector<BltBlock>& blocks);
  void solveLinearLoop(bool statesNeedIt, std::unordered_map<SymbolId, Ex>& solved);
  bool eliminate(int eq, int var, std::unordered_map<SymbolId, Ex>& solved);
  std::size_t unknownsIn(Ex e);
  std::optional<Ex> solveExplicitly(Ex r, int var, const std::unordered_map<SymbolId, Ex>& solved);
  [[noreturn]] void reportHighIndex(const Incidence& inc, const Matching& m);

  // --- The DAE and event tapes (compile_tapes.cpp)
  void assembleDae();
  void rejectCancelledRows(const std::vector<std::map<int, Ex>>& columns);
  std::vector<std::size_t> actionOrder(const flat::WhenBranch& branch,
                                       const std::function<Ex(Ex)>& closed);
  template <typename SlotOf>
  void assembleEvents(const std::unordered_map<SymbolId, Ex>& finalMap, const SlotOf& slotOf);
  template <typename SlotOf>
  void assemblePreTape(const SlotOf& slotOf);

  CompiledModel cm_;
  std::shared_ptr<const flat::Model>* beforeIndexReduction_ = nullptr;
  std::vector<int> unknowns_;
  std::vector<int> mustEliminate_;
  std::vector<Ex> residual_;
  std::vector<bool> removed_;
  std::unordered_map<int, std::pair<int, double>> aliasParent_;
  std::unordered_map<SymbolId, Ex> aliasMap_;
  std::vector<int> equations_;
  std::vector<int> roots_;
  // The matching problem's column of each variable in roots_.
  std::unordered_map<int, int> column_;
  std::vector<bool> isState_;
  std::vector<int> daeEquations_, daeVariables_;
  std::unordered_map<SymbolId, Ex> solved_;
  // For each variable solved explicitly: whether its value follows time or events.
  std::unordered_map<SymbolId, bool> solvedFollowsTime_;
  IndexReductionResult ir_;
  std::unordered_set<int> dynamicEquation_, dynamicVariable_;
};

}  // namespace detail

}  // namespace pneumo::structure
