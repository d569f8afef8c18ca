// NAME_model.cpp's start: parameter bindings, start values, sample schedules, the initialisation.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "codegen/code_text.h"
#include "codegen/generator.h"

namespace pneumo::codegen::detail {

std::string Generator::emitParameters() {
  std::string s =
      "// The parameter bank from par, fixed values, and the parameters bound to others.\n";
  s += "void Model::applyParameters() {\n";
  for (std::size_t slot = 0; slot < np_; ++slot) {
    const std::string name = commentSafe(fm_.variables[cm_.parameterVar[slot]].name);
    switch (kind_[slot]) {
      case ParamKind::Field:
        s += "  p_[" + str(slot) + "] = par." + field_[slot] + ";\n";
        break;
      case ParamKind::Fixed:
        s += "  p_[" + str(slot) + "] = " + literal(defaults_[slot]) + ";  // " + name +
             " (fixed)\n";
        break;
      default:
        break;
    }
  }
  s += "  computeParameters();\n}\n\n";
  s += "// Parameters whose bindings use other parameters, in dependency order.\n";
  s += "void Model::computeParameters() {\n  const double t = t0_;\n  (void)t;\n";
  for (int slot : computedOrder_) {
    const flat::Variable& v = fm_.variables[cm_.parameterVar[slot]];
    s += "  // " + commentSafe(v.name) + "\n  {\n";
    s += printTape(tapeOf({*v.binding}), Banks{}, "    ", [&](std::size_t, const std::string& e) {
      return "p_[" + str(slot) + "] = " + e + ";";
    });
    s += "  }\n";
  }
  s += "}\n\n";
  return s;
}

std::string Generator::emitStarts() {
  std::vector<sym::Ex> roots;
  std::vector<std::string> targets;
  for (int k = 0; k < n_; ++k) {
    const flat::Variable& v = fm_.variables[cm_.unknownVar[k]];
    roots.push_back(v.start ? *v.start : fm_.graph.zero());
    targets.push_back("start_[" + str(k) + "]");
  }
  const std::vector<int> inputs = topLevel(flat::Causality::Input);
  std::string s =
      "// Start values of the unknowns, the discrete variables and the inputs not set.\n";
  s += "void Model::startValues() {\n  const double t = t0_;\n  (void)t;\n";
  std::string after;
  for (std::size_t slot = 0; slot < np_; ++slot) {
    if (kind_[slot] != ParamKind::Discrete && kind_[slot] != ParamKind::Input) continue;
    const flat::Variable& v = fm_.variables[cm_.parameterVar[slot]];
    roots.push_back(v.start ? *v.start : fm_.graph.zero());
    targets.push_back("p_[" + str(slot) + "]");
    if (kind_[slot] == ParamKind::Input) {
      const std::size_t k = static_cast<std::size_t>(
          std::find(inputs.begin(), inputs.end(), cm_.parameterVar[slot]) - inputs.begin());
      targets.back() = "startInput" + str(k);
      after += "  if (inputSet_[" + str(k) + "]) {\n    p_[" + str(slot) + "] = input_[" + str(k) +
               "];\n  } else {\n    p_[" + str(slot) + "] = startInput" + str(k) +
               ";\n    input_[" + str(k) + "] = startInput" + str(k) + ";\n  }\n";
    }
  }
  if (!roots.empty()) {
    s += "  double out[" + dim(roots.size()) + "];\n";
    s += printTape(tapeOf(roots), Banks{}, "  ", [](std::size_t i, const std::string& e) {
      return "out[" + str(i) + "] = " + e + ";";
    });
    for (std::size_t i = 0; i < targets.size(); ++i) {
      if (targets[i].rfind("startInput", 0) == 0) {
        s += "  const double " + targets[i] + " = out[" + str(i) + "];\n";
      } else {
        s += "  " + targets[i] + " = out[" + str(i) + "];\n";
      }
    }
  }
  s += after;
  s += "  for (int k = 0; k < kNumUnknowns; ++k) {\n    y_[k] = start_[k];\n    yp_[k] = 0.0;\n  "
       "}\n}\n\n";
  return s;
}

std::string Generator::emitSamples() {
  std::string s = "// Sample instants in steps; false when one does not fall on the step.\n";
  s += "bool Model::scheduleSamples() {\n  const double t = t0_;\n  (void)t;\n";
  if (!fm_.samples.empty()) {
    s += "  double parts[" + dim(2 * fm_.samples.size()) + "];\n";
    s += printTape(cm_.events.sampleTape, Banks{}, "  ", [](std::size_t i, const std::string& e) {
      return "parts[" + str(i) + "] = " + e + ";";
    });
    s += "  for (int k = 0; k < kNumSamples; ++k) {\n";
    s += "    const double every = parts[2 * k + 1] / h_, offset = (parts[2 * k] - t0_) / h_;\n";
    s += "    sampleEvery_[k] = std::lround(every);\n    sampleOffset_[k] = "
         "std::lround(offset);\n";
    s += "    const double tolEvery = " + literal(kMultipleTolerance) +
         " * (std::fabs(every) > 1.0 ? std::fabs(every) : 1.0);\n";
    s += "    const double tolOffset = " + literal(kMultipleTolerance) +
         " * (std::fabs(offset) > 1.0 ? std::fabs(offset) : 1.0);\n";
    s += "    if (!(parts[2 * k + 1] > 0.0) || sampleEvery_[k] < 1 ||\n";
    s += "        std::fabs(every - static_cast<double>(sampleEvery_[k])) > tolEvery ||\n";
    s += "        std::fabs(offset - static_cast<double>(sampleOffset_[k])) > tolOffset ||\n";
    s += "        sampleEvery_[k] % substeps_ != 0 || sampleOffset_[k] % substeps_ != 0) {\n";
    s += "      return false;\n    }\n  }\n";
  }
  s += "  return true;\n}\n\n";
  return s;
}

std::string Generator::emitInit() {
  const structure::InitialProblem& ip = cm_.initial;
  std::string s;
  const int m = st_.size();
  // Which bank each initialisation unknown is.
  auto target = [&](int j) {
    const int c = st_.columns[j];
    if (c < n_) return "y_[" + str(c) + "]";
    if (c < 2 * n_) return "yp_[" + str(c - n_) + "]";
    return "p_[" + str(ip.slotOfColumn(n_, c)) + "]";
  };
  s += "// The initialisation's unknowns: y, y' of states and parameters with fixed = false.\n";
  s += "void Model::initLoad(const double* z) {\n  (void)z;\n";
  for (int j = 0; j < m; ++j) s += "  " + target(j) + " = z[" + str(j) + "];\n";
  s += "}\n\nvoid Model::initGuess(double* z) const {\n  (void)z;\n";
  for (int j = 0; j < m; ++j) s += "  z[" + str(j) + "] = " + target(j) + ";\n";
  s += "}\n\n";
  Banks initBanks;
  initBanks.cj = "1.0";
  s += "// The initialisation's residuals: DAE and initial equations, then fixed start values.\n";
  s += "void Model::initResidual(const double* z, double* r) {\n  initLoad(z);\n  const double t "
       "= t0_;\n  (void)t;\n  (void)r;\n";
  if (ip.residualTape.numOutputs() > 0) {
    s += "  double all[" + dim(ip.residualTape.numOutputs()) + "];\n";
    s += printTape(ip.residualTape, initBanks, "  ", [](std::size_t i, const std::string& e) {
      return "all[" + str(i) + "] = " + e + ";";
    });
  }
  std::size_t i = 0;
  for (int row : st_.rows) s += "  r[" + str(i++) + "] = all[" + str(row) + "];\n";
  for (int k : st_.startRows)
    s += "  r[" + str(i++) + "] = y_[" + str(k) + "] - start_[" + str(k) + "];\n";
  for (int k : st_.steadyRows) s += "  r[" + str(i++) + "] = yp_[" + str(k) + "];\n";
  s += "}\n\n";
  s += "// The initialisation's Jacobian on kInitColPtr/kInitRowIdx.\n";
  s += "void Model::initJacobian(const double* z, double* values) {\n  initLoad(z);\n  const "
       "double t = t0_;\n  (void)t;\n  (void)values;\n";
  bool needAll =
      std::any_of(initSource_.begin(), initSource_.end(), [](int src) { return src >= 0; });
  if (ip.jacobianTape.numOutputs() > 0 && needAll) {
    s += "  double all[" + dim(ip.jacobianTape.numOutputs()) + "];\n";
    s += printTape(ip.jacobianTape, initBanks, "  ", [](std::size_t k, const std::string& e) {
      return "all[" + str(k) + "] = " + e + ";";
    });
  }
  for (std::size_t p = 0; p < initSource_.size(); ++p) {
    s += "  values[" + str(p) +
         "] = " + (initSource_[p] >= 0 ? "all[" + str(initSource_[p]) + "]" : std::string("1.0")) +
         ";\n";
  }
  s += "}\n\n";
  s += "// Consistent y, y' and free parameters at t0_ by a damped Newton method (bounded).\n";
  s += "bool Model::initialize() {\n";
  s += "  initial_ = 1.0;\n";
  s += "  double z[kInitSize > 0 ? kInitSize : 1];\n  initGuess(z);\n";
  s += "  const pneumo::rt::NewtonResult r = pneumo::rt::dampedNewton<kInitSize, "
       "kInitNonZeros>(\n";
  s += "      initLu_, kInitRowIdx, kInitColOf, kInitScale, z, kInitIterations, 1e-10,\n";
  s += "      [this](const double* x, double* res) { initResidual(x, res); },\n";
  s += "      [this](const double* x, double* values) { initJacobian(x, values); });\n";
  s += "  initLoad(z);\n  initial_ = 0.0;\n  initIterations_ = r.iterations;\n";
  s += "  for (int k = 0; k < kNumUnknowns; ++k) {\n    if (!kDifferential[k]) yp_[k] = 0.0;\n  "
       "}\n";
  s += "  return r.converged;\n}\n\n";
  s += "bool Model::init(double step, double startTime) {\n";
  s += "  h_ = step / substeps_;\n  t0_ = startTime;\n  t_ = startTime;\n  n_ = 0;\n  events_ = "
       "0;\n";
  s += "  error_ = Error::None;\n  errorIndex_ = -1;\n  terminated_ = false;\n";
  s += "  offGrid_ = false;\n  restartNext_ = false;\n";
  s += "  stepper_.stats = pneumo::rt::StepStats{};\n";
  s += "  applyParameters();\n  startValues();\n";
  s += "  if (!(h_ > 0.0) || !scheduleSamples()) {\n    error_ = Error::SampleNotMultiple;\n    "
       "return false;\n  }\n";
  s += "  // The discrete state at the start: pre() at the start values, relations as they "
       "stand.\n";
  s += "  for (int k = 0; k < kNumSamples; ++k) smp_[k] = 0.0;\n";
  s += "  initial_ = 0.0;\n  refreshPre();\n  updateRelations(t_);\n";
  s += "  if (!initialize()) {\n    error_ = Error::InitFailed;\n    return false;\n  }\n";
  s += "  // Parameters bound to free ones follow them.\n  computeParameters();\n";
  s += "  // The initial event: initial() and the samples due at the start.\n";
  s += "  for (int k = 0; k < kNumSamples; ++k) smp_[k] = sampleOffset_[k] <= 0 && "
       "(-sampleOffset_[k]) % sampleEvery_[k] == 0 ? 1.0 : 0.0;\n";
  s += "  handleEvent(true);\n";
  s += "  stepper_.reset(true);\n";
  s += "  computeOutputs();\n";
  s += "  return error_ == Error::None;\n}\n\n";
  return s;
}

}  // namespace pneumo::codegen::detail
