// Flattening driver: the order of the passes over the instance tree, and the
// experiment annotation of the top class, the checks on the whole flat model.
#include "engine/flatten/flatten.h"

#include "engine/flatten/flattener.h"

namespace pneumo::flat {

namespace detail {

Model Flattener::run() {
  model_.name = Library::fullName(topClass_);
  model_.loc = topClass_->loc;
  if (topClass_->partial) {
    throw ModelError(topClass_->loc, "cannot simulate partial class '" + topClass_->name +
                                         "': extend it in a complete model");
  }
  if (topClass_->restriction == lang::Restriction::Package ||
      topClass_->restriction == lang::Restriction::Function ||
      topClass_->restriction == lang::Restriction::Type ||
      topClass_->restriction == lang::Restriction::Connector) {
    throw ModelError(topClass_->loc, std::string("'") + topClass_->name + "' is a " +
                                         lang::restrictionName(topClass_->restriction) +
                                         ", not a model: choose a model with --model");
  }
  root_.name = "";
  root_.path = "";
  root_.loc = topClass_->loc;
  elaborateClass(root_, topClass_, Mod{});
  completeInstanceTree();
  elaborateExpandableConnectors();
  createVariables(root_);
  markDimensionParameters();
  markConditionParameters();
  translateAttributes();
  bindDiscreteInitialParameters();
  collectEquations(root_);
  generateConnections();
  addOutsideStreamEquations();
  resolveInStreams();
  checkTimeAndPre();
  readExperiment();
  readOptimization();
  return std::move(model_);
}

// A variable may not be called time (the built-in one), and pre() outside when-clauses
// takes a discrete-time variable: assigned in a when-clause, discrete, Integer or Boolean.
void Flattener::checkTimeAndPre() {
  for (const flat::Variable& v : model_.variables) {
    std::string_view leaf = v.name;
    if (std::size_t dot = leaf.rfind('.'); dot != std::string_view::npos)
      leaf = leaf.substr(dot + 1);
    if (leaf == "time") {
      throw ModelError(
          v.loc,
          "a variable cannot be named 'time': that name is the built-in simulation time, "
          "which every equation that writes 'time' refers to; rename the variable");
    }
  }
  std::vector<bool> assigned(model_.variables.size(), false);
  for (const flat::WhenClause& w : model_.whenClauses) {
    for (const flat::WhenBranch& b : w.branches) {
      for (const flat::WhenAction& a : b.actions) {
        if (a.kind == flat::WhenAction::Kind::Assign && a.var >= 0) assigned[a.var] = true;
      }
    }
  }
  for (const flat::Equation& e : model_.equations) {
    for (Ex side : {e.lhs, e.rhs}) {
      for (sym::SymbolId s : model_.graph.symbols(side)) {
        if (!flat::isPreSymbol(s)) continue;
        std::size_t var = s - flat::kPreBase;
        if (var >= model_.variables.size()) continue;
        const flat::Variable& v = model_.variables[var];
        if (v.type != BaseType::Real || v.variability != lang::Variability::Continuous ||
            assigned[var])
          continue;
        throw ModelError(
            e.loc,
            "pre(" + v.name + ") outside a when-clause: '" + v.name +
                "' is a continuous variable, whose left limit is itself; pre() applies to "
                "discrete-time variables (assigned in a when-clause, discrete, Integer or "
                "Boolean), and to continuous ones only inside when-clauses",
            {{v.loc, "'" + v.name + "' declared here"}});
      }
    }
  }
}

void Flattener::readExperiment() {
  for (const lang::ElementModifier& arg : topClass_->annotation.args) {
    if (arg.path.size() != 1 || arg.path[0] != "experiment") continue;
    for (const lang::ElementModifier& setting : arg.mod->args) {
      const std::string& key = setting.path[0];
      if (!setting.mod->value) continue;
      Value v = translate(*setting.mod->value, Scope{nullptr, topClass_});
      double value = 0.0;
      if (!model_.graph.isConst(v.ex, &value)) {
        throw ModelError(setting.loc, "experiment(" + key + ") must be a number");
      }
      if (key == "StartTime")
        model_.experiment.startTime = value;
      else if (key == "StopTime")
        model_.experiment.stopTime = value;
      else if (key == "Interval")
        model_.experiment.interval = value;
      else if (key == "Tolerance")
        model_.experiment.tolerance = value;
    }
  }
}

}  // namespace detail

Model flatten(Library& library, lang::ClassDef* top) {
  return detail::Flattener(library, top).run();
}

}  // namespace pneumo::flat
