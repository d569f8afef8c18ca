// Flattening driver: the order of the passes over the instance tree, and the
// experiment annotation of the top class.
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
  createVariables(root_);
  translateAttributes();
  collectEquations(root_);
  generateConnections();
  addOutsideStreamEquations();
  resolveInStreams();
  readExperiment();
  readOptimization();
  return std::move(model_);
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
