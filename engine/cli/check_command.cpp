// `pneumo flatten` (the flat model as text) and `pneumo check` (balance, structure and sizes).
#include <algorithm>
#include <cstdio>

#include "engine/cli/commands.h"
#include "pneumo/flat_model.h"

namespace pneumo::cli {

namespace {

void printCheck(const CheckReport& r) {
  std::printf("model %s: balanced, %d equations, %d unknowns, %d parameters\n", r.model.c_str(),
              r.equations, r.unknowns, r.parameters);
  // Index reduction: the structural index, what was differentiated, the dummy derivatives and the
  // state choice.
  auto list = [](const char* label, const std::vector<std::string>& items, const char* separator) {
    if (items.empty()) return;
    std::printf("  %s:", label);
    for (std::size_t k = 0; k < items.size(); ++k)
      std::printf("%s %s", k ? separator : "", items[k].c_str());
    std::printf("\n");
  };
  if (r.differentiations == 0) {
    std::printf("  index: 1 (no index reduction needed)\n");
  } else {
    std::printf(
        "  index: %d, reduced to 1 (Pantelides: %d equation differentiation%s; dummy "
        "derivatives)\n",
        r.index, r.differentiations, r.differentiations == 1 ? "" : "s");
    list("differentiated", r.differentiatedEquations, ",");
    list("dummy derivatives", r.dummyDerivatives, "");
    for (const std::string& s : r.stateSelection) std::printf("  state selection: %s\n", s.c_str());
  }
  std::printf(
      "  alias elimination removed %d variables; %d more were solved explicitly (%d of them inside "
      "algebraic loops)\n",
      r.aliases, r.eliminated, r.eliminatedInLoops);
  std::printf("  DAE for IDA: %d unknowns (%d states, %d algebraic), Jacobian %d non-zeros\n",
              r.daeSize, r.states, r.daeSize - r.states, r.jacobianNonZeros);
  // Tape lengths, and how many instructions depend on parameters alone (run once per parameter
  // set).
  std::printf(
      "  tapes: residual %d instructions (%d on parameters alone, computed once per parameter "
      "set), "
      "Jacobian %d (%d)\n",
      r.residualInstructions, r.residualOnParameters, r.jacobianInstructions,
      r.jacobianOnParameters);
  int largest = 0;
  for (int s : r.blockSizes) largest = std::max(largest, s);
  int tears = 0;
  for (const AlgebraicLoop& b : r.loops) {
    if (!b.closedForm) tears += static_cast<int>(b.tearingVariables.size());
  }
  std::printf(
      "  BLT: %zu blocks, largest %d; algebraic loops: %zu, torn to %d iteration variable%s\n",
      r.blockSizes.size(), largest, r.loops.size(), tears, tears == 1 ? "" : "s");
  // Each loop's size and tearing variables (at most 12 loops and 8 names per loop listed).
  for (std::size_t k = 0; k < r.loops.size() && k < 12; ++k) {
    const AlgebraicLoop& b = r.loops[k];
    if (b.closedForm) {
      std::printf("    loop %zu: %d equations, linear in one variable, solved in closed form:",
                  k + 1, b.equations);
    } else if (!b.keptWhole && b.maxFill > 0) {
      std::printf(
          "    loop %zu: %d equations, %d solved explicitly, each from at most %d tearing "
          "variables, tearing:",
          k + 1, b.equations, b.solvedExplicitly, b.maxFill);
    } else if (!b.keptWhole) {
      std::printf("    loop %zu: %d equations, %d solved explicitly, tearing:", k + 1, b.equations,
                  b.solvedExplicitly);
    } else {
      std::printf(
          "    loop %zu: %d equations, kept whole for IDA (its %d explicit equations would couple "
          "every tearing "
          "variable to the others), tearing:",
          k + 1, b.equations, b.solvedExplicitly);
    }
    for (std::size_t j = 0; j < b.tearingVariables.size() && j < 8; ++j) {
      std::printf(" %s", b.tearingVariables[j].c_str());
    }
    if (b.tearingVariables.size() > 8)
      std::printf(" ... (%zu more)", b.tearingVariables.size() - 8);
    std::printf("\n");
  }
  if (r.loops.size() > 12) std::printf("    ... and %zu more loops\n", r.loops.size() - 12);
  std::printf("  states:");
  for (const std::string& s : r.stateNames) std::printf(" %s", s.c_str());
  std::printf("\n");
}

}  // namespace

int runFlatten(const Arguments& args) {
  FlatModel model = FlatModel::fromFile(args.file, args.load);
  for (const Diagnostic& w : model.warnings()) std::fputs(w.formatted.c_str(), stderr);
  std::fputs(model.text().c_str(), stdout);
  return kExitOk;
}

int runCheck(const Arguments& args, const Model& model) {
  // Parameter values and bounds, a square, structurally regular initialisation problem, and
  // redundant initial equations that hold (warnings) are part of a model's consistency.
  CheckReport report =
      model.check(CheckOptions{.init = args.sim.init, .parameters = args.sim.parameters});
  for (const Diagnostic& w : report.initWarnings) std::fputs(w.formatted.c_str(), stderr);
  printCheck(report);
  return kExitOk;
}

}  // namespace pneumo::cli
