// NAME_model.cpp: the residual, the Jacobian, the variables, relations and outputs as
// straight-line code, the step with its mode redos, tables and the sparse LU programs.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "codegen/code_text.h"
#include "codegen/generator.h"

namespace pneumo::codegen::detail {

void Generator::emitSource() {
  const CompiledModel::Events& ev = cm_.events;
  const std::vector<int> inputs = topLevel(flat::Causality::Input),
                         outputs = topLevel(flat::Causality::Output);
  const std::vector<int> cols = logColumns();
  std::string body;
  Banks members;
  Banks args;
  args.y = "y";
  args.yp = "yp";

  // Names and tables of the model.
  body += "const char* const Model::kModelName = \"" + escaped(fm_.name) + "\";\n\n";
  body += "const char* const Model::kVariableNames[" + dim(nv_) + "] = {\n";
  for (std::size_t v = 0; v < nv_; ++v) body += "    \"" + escaped(fm_.variables[v].name) + "\",\n";
  if (nv_ == 0) body += "    \"\",\n";
  body += "};\n\n";
  body += "const ParameterInfo Model::kParameters[" +
          dim(static_cast<std::size_t>(std::count(kind_.begin(), kind_.end(), ParamKind::Field))) +
          "] = {\n";
  bool anyField = false;
  for (std::size_t slot = 0; slot < np_; ++slot) {
    if (kind_[slot] != ParamKind::Field) continue;
    anyField = true;
    body += "    {\"" + escaped(fm_.variables[cm_.parameterVar[slot]].name) +
            "\", &Parameters::" + field_[slot] + "},\n";
  }
  if (!anyField) body += "    {\"\", nullptr},\n";
  body += "};\n\n";
  body += "const int Model::kLogColumns[" + dim(cols.size()) + "] = {" + intList(cols) + "};\n";
  body +=
      "const int Model::kInputVariables[" + dim(inputs.size()) + "] = {" + intList(inputs) + "};\n";
  body += "const int Model::kOutputVariables[" + dim(outputs.size()) + "] = {" + intList(outputs) +
          "};\n\n";

  body += "Model::Model() : lu_(" +
          std::string(stepDense_ ? "kColPtr, kRowIdx" : "kStepLu, kColPtr, kRowIdx") +
          "), projLu_(" + (stepDense_ ? "kColPtr, kRowIdx" : "kProjLu, kColPtr, kRowIdx") +
          "), initLu_(" + (dense(st_.size()) ? "kInitColPtr, kInitRowIdx" : "kInitLu") +
          "), stepper_(lu_, kDifferential, kScale) {\n";
  body +=
      "  stepper_.options.scheme = pneumo::rt::Scheme::" + schemeEnumerator(opt_.scheme) + ";\n";
  body += "  stepper_.options.newtonIterations = " + str(opt_.newtonIterations) + ";\n";
  body += "  applyParameters();\n}\n\n";

  // Residual and Jacobian.
  body += "// F(t, y, y') = 0: one residual per DAE equation.\n";
  body += "void Model::residual(double t, const double* y, const double* yp, double* r) {\n";
  body += "  (void)t;\n  (void)y;\n  (void)yp;\n  (void)r;\n";
  body += printTape(cm_.residualTape, args, "  ", [](std::size_t i, const std::string& e) {
    return "r[" + str(i) + "] = " + e + ";";
  });
  body += "}\n\n";
  body += "// dF/dy + cj dF/dy' at the CSC entries of kColPtr/kRowIdx.\n";
  body +=
      "void Model::jacobian(double t, const double* y, const double* yp, double cj, double* "
      "values) {\n";
  body += "  (void)t;\n  (void)y;\n  (void)yp;\n  (void)cj;\n  (void)values;\n";
  body += printTape(cm_.jacobianTape, args, "  ", [](std::size_t i, const std::string& e) {
    return "values[" + str(i) + "] = " + e + ";";
  });
  body += "}\n\n";

  // Variables.
  body += "// Every flat variable, then the assertion conditions, at (t, y_, yp_).\n";
  body += "void Model::computeVariables(double t) {\n  (void)t;\n";
  body += printTape(cm_.outputTape, members, "  ", [](std::size_t i, const std::string& e) {
    return "vars_[" + str(i) + "] = " + e + ";";
  });
  body += "}\n\n";
  body += "void Model::variables(double* values) {\n  computeVariables(t_);\n";
  body += "  for (int k = 0; k < kNumVariables; ++k) values[k] = vars_[k];\n";
  body += "  // A failed assertion stops the model.\n";
  body += "  for (int a = 0; a < kNumAssertions; ++a) {\n";
  body += "    if (vars_[kNumVariables + a] == 0.0 && error_ == Error::None) {\n";
  body += "      error_ = Error::Assertion;\n      errorIndex_ = a;\n    }\n  }\n}\n\n";
  body += emitPreAndOutputs(outputs);

  // Relations and conditions.
  body += "// The literal value of every event relation.\n";
  body += "inline void Model::relationValues(double t, double* out) {\n  (void)t;\n  (void)out;\n";
  body += printTape(ev.relationTape, members, "  ", [](std::size_t i, const std::string& e) {
    return "out[" + str(i) + "] = " + e + ";";
  });
  body += "}\n\n";
  body += "// Relations take their literal values; true when one changed.\n";
  body += "// fresh: relLiteral_ already holds the values at t.\n";
  body +=
      "inline bool Model::updateRelations(double t, bool fresh) {\n  if (!fresh) "
      "relationValues(t, "
      "relLiteral_);\n  bool changed = false;\n";
  body +=
      "  for (int k = 0; k < kNumRelations; ++k) {\n    changed = changed || relLiteral_[k] != "
      "rel_[k];\n    rel_[k] = relLiteral_[k];\n  }\n";
  body += "  return changed;\n}\n\n";
  body += "// Every when-condition component.\n";
  body += "inline void Model::conditions(double t, double* out) {\n  (void)t;\n  (void)out;\n";
  body += printTape(ev.whenTape, members, "  ", [](std::size_t i, const std::string& e) {
    return "out[" + str(i) + "] = " + e + ";";
  });
  body += "}\n\n";
  body += emitWhen();
  body += emitEvent();
  body += emitProjection();

  // Parameters and start values.
  body += emitParameters();
  body += emitStarts();
  body += emitSamples();
  body += emitInit();

  // Inputs and stepping.
  body +=
      "double Model::input(int k) const { return k >= 0 && k < kNumInputs ? input_[k] : 0.0; "
      "}\n\n";
  body +=
      "// One fixed step with the discrete state held, then the events found at its end:\n"
      "// samples due at the new step, and relations whose value changed during it.\n";
  // After a step: which samples are due at step n_ (smp_), and whether a relation changed
  // over the step (evaluated just after t_): the same in the implicit and explicit substeps.
  const std::string samplesDueAndRelationsCrossed =
      "  bool due = false;\n"
      "  for (int k = 0; k < kNumSamples; ++k) {\n"
      "    const long m = n_ - sampleOffset_[k];\n"
      "    smp_[k] = onGrid && m >= 0 && m % sampleEvery_[k] == 0 ? 1.0 : 0.0;\n"
      "    due = due || smp_[k] != 0.0;\n  }\n"
      "  relationValues(t_ + " +
      literal(kTimeNudge) +
      " * h_, relLiteral_);\n"
      "  bool crossed = false;\n"
      "  for (int k = 0; k < kNumRelations; ++k) crossed = crossed || relLiteral_[k] != "
      "rel_[k];\n";
  body +=
      "// One fixed step of the caller: substeps_ integration substeps, each with its events.\n";
  body += "bool Model::step() {\n";
  body += "  bool ok = true;\n";
  body += "  for (int s = 0; s < substeps_; ++s) ok = substep() && ok;\n";
  body += "  computeOutputs();\n";
  body += "  return ok;\n}\n\n";
  body +=
      "bool Model::advanceTo(double tEnd) {\n  const bool ok = substepTo(tEnd);\n  "
      "computeOutputs();\n  return ok;\n}\n\n";
  body += "bool Model::substep() { return substepTo(t0_ + static_cast<double>(n_ + 1) * h_); }\n\n";
  body +=
      "// One substep to tEnd, at most to the next grid point: there n_ advances and the "
      "samples due\n"
      "// fire; short of it the model stays between two grid points.\n";
  body += "bool Model::substepTo(double tEnd) {\n";
  body += "  if (error_ != Error::None || terminated_) return false;\n";
  body += "  const double tGrid = t0_ + static_cast<double>(n_ + 1) * h_;\n";
  body += "  const bool onGrid = !(tEnd < tGrid);\n";
  body += "  const double tNext = onGrid ? tGrid : tEnd;\n";
  body +=
      "  // A step of another size than h_ starts the scheme afresh (BDF2 assumes equal "
      "steps).\n";
  body += "  const bool resized = !onGrid || offGrid_;\n";
  body += "  const double h = resized ? tNext - t_ : h_;\n";
  body += "  if (resized || restartNext_) stepper_.restart(true);\n";
  body += "  restartNext_ = resized;\n";
  body +=
      "  // Mode relations (relations of the state that the equations read) take the value they\n"
      "  // have at the step's end: when one changed, the step is taken again from its start\n"
      "  // with the new value (at most kMaxModeRedos times), so a cable that becomes taut or\n"
      "  // an end stop that is hit acts within the step instead of one step late.\n";
  body += "  bool switched = false;\n";
  body +=
      "  if (stepper_.options.scheme == pneumo::rt::Scheme::ExplicitEuler) return "
      "explicitSubstep(tNext, h, onGrid);\n";
  body += "  if (kNumModeRelations > 0) stepper_.checkpoint(y_, yp_);\n";
  body += "  // A model without continuous unknowns (a controller) has nothing to integrate.\n";
  body += "  bool converged = kNumUnknowns == 0 || stepper_.step(*this, tNext, h, y_, yp_);\n";
  body += "  for (int redo = 0; redo < modeRedos_ && kNumModeRelations > 0; ++redo) {\n";
  body += "    relationValues(tNext + " + literal(kTimeNudge) + " * h_, relLiteral_);\n";
  body += "    bool changed = false;\n";
  body += "    for (int q = 0; q < kNumModeRelations; ++q) {\n";
  body += "      const int k = kModeRelations[q];\n";
  body += "      changed = changed || relLiteral_[k] != rel_[k];\n";
  body += "      rel_[k] = relLiteral_[k];\n    }\n";
  body += "    if (!changed) break;\n";
  body += "    switched = true;\n";
  body += "    stepper_.rollback(y_, yp_);\n";
  body += "    converged = stepper_.step(*this, tNext, h, y_, yp_);\n  }\n";
  body += "  if (onGrid) ++n_;\n  t_ = tNext;\n  offGrid_ = !onGrid;\n";
  body += samplesDueAndRelationsCrossed;
  body +=
      "  if (due || crossed || switched) {\n    ++events_;\n    if (handleEvent(false, true)) "
      "{\n";
  body += "      projectConsistent(stepper_.options.projectionIterations);\n";
  body += "      stepper_.restart(false);\n    }\n  }\n";
  body += "  return converged && error_ == Error::None && !terminated_;\n}\n\n";
  body +=
      "// Explicit Euler (for comparison, not for the rig): the states move along y' of\n"
      "// the last point, then the algebraic unknowns and y' are made consistent.\n";
  body += "bool Model::explicitSubstep(double tNext, double h, bool onGrid) {\n";
  body += "  for (int k = 0; k < kNumUnknowns; ++k) {\n";
  body += "    if (kDifferential[k]) y_[k] += h * yp_[k];\n  }\n";
  body += "  if (onGrid) ++n_;\n  t_ = tNext;\n  offGrid_ = !onGrid;\n";
  body += "  projectConsistent(stepper_.options.newtonIterations);\n";
  body += "  bool finite = true;\n";
  body +=
      "  for (int k = 0; k < kNumUnknowns; ++k) finite = finite && std::isfinite(y_[k]) && "
      "std::isfinite(yp_[k]);\n";
  body += samplesDueAndRelationsCrossed;
  body +=
      "  if ((due || crossed) && finite) {\n    ++events_;\n    if (handleEvent(false, true)) "
      "projectConsistent(stepper_.options.newtonIterations);\n  }\n";
  body += "  return finite && error_ == Error::None && !terminated_;\n}\n\n";

  std::string s;
  s += "// " + name_ + "_model.cpp: model " + fm_.name +
       ", generated by pneumo codegen. Do not edit.\n";
  s += "#include \"" + name_ + "_model.h\"\n\n";
  s += "#include <cmath>\n#include <limits>\n\n#include \"runtime/newton.h\"\n#include "
       "\"runtime/tape_ops.h\"\n\n";
  s += "namespace " + name_ + " {\n\nnamespace {\n\n";
  s += "// CSC pattern of the Newton matrix dF/dy + cj dF/dy'.\n";
  s += "[[maybe_unused]] const int kColPtr[] = {" + intList(cm_.pattern.colPtr) + "};\n";
  s += "[[maybe_unused]] const int kRowIdx[] = {" + intList(cm_.pattern.rowIdx) + "};\n";
  s += "// Relations of the state that the residual reads (mode switches within a step).\n";
  s += "[[maybe_unused]] const int kModeRelations[] = {" + intList(modeRelations_) + "};\n";
  s += "// Which unknowns are states (y' appears), and their nominal sizes.\n";
  s += "[[maybe_unused]] const bool kDifferential[] = {";
  for (int k = 0; k < n_; ++k)
    s += std::string(k ? ", " : "") + (cm_.differential[k] ? "true" : "false");
  s += std::string(n_ == 0 ? "false" : "") + "};\n";
  s += "[[maybe_unused]] const double kScale[] = {";
  for (int k = 0; k < n_; ++k) {
    const flat::Variable& v = fm_.variables[cm_.unknownVar[k]];
    double scale = v.nominal ? std::abs(fm_.graph.evaluate(
                                   *v.nominal, [&](sym::SymbolId sy) { return paramValue(sy); }))
                             : 1.0;
    if (!(scale > 0.0) || !std::isfinite(scale)) scale = 1.0;
    s += (k ? ", " : "") + literal(scale);
  }
  s += std::string(n_ == 0 ? "1.0" : "") + "};\n";
  s += "// The initialisation's CSC pattern, the column of each entry and the unknowns' nominal "
       "sizes.\n";
  s += "[[maybe_unused]] const int kInitColPtr[] = {" + intList(initColPtr_) + "};\n";
  s += "[[maybe_unused]] const int kInitRowIdx[] = {" + intList(initRowIdx_) + "};\n";
  s += "[[maybe_unused]] const int kInitColOf[] = {" + intList(initColOf_) + "};\n";
  s += "[[maybe_unused]] const double kInitScale[] = {";
  for (std::size_t j = 0; j < initScale_.size(); ++j) s += (j ? ", " : "") + literal(initScale_[j]);
  s += std::string(initScale_.empty() ? "1.0" : "") + "};\n";
  if (!stepDense_) s += emitLuProgram(stepLu_, "kStepLu");
  if (!stepDense_) s += emitLuProgram(projLu_, "kProjLu");
  if (!dense(st_.size())) s += emitLuProgram(initLu_, "kInitLu");
  // (Printing the functions may add tables: they come first, the functions after them.)
  const std::string functions = functions_.definitions(printer_);
  s += tables_.definitions();
  s += functions;
  s += "// The message of each assert(): the equations' ones, then those in when-clauses.\n";
  s += "const char* const kAssertionMessages[] = {";
  {
    std::vector<std::string> messages;
    for (const flat::Assertion& a : fm_.assertions) messages.push_back(a.message);
    messages.insert(messages.end(), whenAssertMessages_.begin(), whenAssertMessages_.end());
    for (std::size_t k = 0; k < messages.size(); ++k)
      s += std::string(k ? ", " : "") + "\"" + escaped(messages[k]) + "\"";
    if (messages.empty()) s += "\"\"";
    s += "};\n";
    body +=
        "const char* Model::assertionMessage() const {\n  return errorIndex_ >= 0 && errorIndex_ "
        "< " +
        str(std::max<std::size_t>(messages.size(), 1)) +
        " ? kAssertionMessages[errorIndex_] : \"\";\n}\n\n";
  }
  s += "\n}  // namespace\n\n";
  s += body;
  s += "}  // namespace " + name_ + "\n";
  put(name_ + "_model.cpp", s);
}

std::string Generator::emitPreAndOutputs(const std::vector<int>& outputs) {
  std::string s = "// pre(v) := v for every variable whose pre() is read (" + str(preVars_.size()) +
                  " of " + str(nv_) + ").\n";
  s += "inline void Model::refreshPre() {\n";
  if (!preVars_.empty()) {
    std::vector<sym::Ex> roots;
    for (int v : preVars_) roots.push_back(cm_.outputExpr[static_cast<std::size_t>(v)]);
    s += "  const double t = t_;\n  (void)t;\n  double now[" + dim(preVars_.size()) + "];\n";
    s += printTape(tapeOf(roots), Banks{}, "  ", [](std::size_t i, const std::string& e) {
      return "now[" + str(i) + "] = " + e + ";";
    });
    for (std::size_t i = 0; i < preVars_.size(); ++i) {
      s += "  pre_[" + str(preVars_[i]) + "] = now[" + str(i) + "];  // " +
           commentSafe(fm_.variables[preVars_[i]].name) + "\n";
    }
  }
  s += "}\n\n";
  s += "// The top-level outputs at (t_, y_, yp_).\n";
  s += "inline void Model::computeOutputs() {\n";
  if (!outputs.empty()) {
    std::vector<sym::Ex> roots;
    for (int v : outputs) roots.push_back(cm_.outputExpr[static_cast<std::size_t>(v)]);
    s += "  const double t = t_;\n  (void)t;\n";
    s += printTape(tapeOf(roots), Banks{}, "  ", [&](std::size_t i, const std::string& e) {
      return "outputs_[" + str(i) + "] = " + e + ";  // " +
             commentSafe(fm_.variables[outputs[i]].name);
    });
  }
  s += "}\n\n";
  return s;
}

}  // namespace pneumo::codegen::detail
