#include "engine/control/linearize.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <unordered_map>

#include "engine/lang/diagnostics.h"
#include "engine/lang/number_text.h"
#include "engine/sym/tape.h"

namespace pneumo::control {

namespace {

using structure::CompiledModel;
using structure::VarRole;

// The tape input banks at a point (structure::Bank order).
struct PointBanks {
  explicit PointBanks(const OperatingPoint& p) : scalars{p.time, 0.0, 0.0} {
    banks = {scalars.data(), p.y.data(),         p.yp.data(),     p.parameters.data(),
             p.pre.data(),   p.relations.data(), p.samples.data()};
  }
  std::array<double, 3> scalars;
  std::array<const double*, structure::kNumBanks> banks;
};

std::vector<double> evalTape(const sym::Tape& tape, const OperatingPoint& p) {
  PointBanks banks(p);
  std::vector<double> out(tape.numOutputs()), work(std::max<std::size_t>(tape.workSize(), 1));
  tape.eval(banks.banks.data(), out.data(), work.data());
  return out;
}

// The bindings of the parameters that depend (through other bindings too) on the given ones,
// each written in terms of parameters that do not: substituted before differentiating, so
// that a derivative with respect to a parameter follows the parameters computed from it.
std::unordered_map<sym::SymbolId, sym::Ex> dependentBindings(CompiledModel& model,
                                                             const std::vector<int>& inputVars) {
  const flat::Model& fm = model.flat;
  sym::Graph& g = model.flat.graph;
  std::unordered_map<sym::SymbolId, sym::Ex> map;
  std::vector<sym::SymbolId> reached;
  for (int v : inputVars) reached.push_back(flat::valueSymbol(static_cast<std::size_t>(v)));
  // Grow the set of dependent parameters until it is closed.
  for (bool grown = true; grown;) {
    grown = false;
    for (std::size_t v = 0; v < fm.variables.size(); ++v) {
      const flat::Variable& var = fm.variables[v];
      const sym::SymbolId self = flat::valueSymbol(v);
      if (model.varInfo[v].role != VarRole::Parameter || !var.binding) continue;
      if (std::find(reached.begin(), reached.end(), self) != reached.end()) continue;
      for (std::size_t r = 0; r < reached.size(); ++r) {
        if (g.dependsOn(*var.binding, reached[r])) {
          map[self] = *var.binding;
          reached.push_back(self);
          grown = true;
          break;
        }
      }
    }
  }
  // Substitute the map into its own values until none reads a dependent parameter.
  for (std::size_t round = 0; round <= map.size(); ++round) {
    bool changed = false;
    for (auto& [symbol, e] : map) {
      sym::Ex next = g.substitute(e, map);
      changed = changed || next != e;
      e = next;
    }
    if (!changed) break;
  }
  return map;
}

}  // namespace

// The partial derivatives of some expressions in (t, y, y', p) with respect to y, y' and a
// few parameter-bank slots, as one tape of the non-zero entries; evaluated into dense blocks.
class Partials {
 public:
  Partials(CompiledModel& model, const std::vector<sym::Ex>& exprs,
           const std::vector<int>& inputVars)
      : rows_(static_cast<int>(exprs.size())),
        n_(static_cast<int>(model.unknownVar.size())),
        inputs_(static_cast<int>(inputVars.size())) {
    sym::Graph& g = model.flat.graph;
    std::unordered_map<int, int> inputColumn;
    for (std::size_t k = 0; k < inputVars.size(); ++k)
      inputColumn[inputVars[k]] = static_cast<int>(k);
    const std::unordered_map<sym::SymbolId, sym::Ex> bindings = dependentBindings(model, inputVars);
    std::vector<sym::Ex> roots;
    for (int row = 0; row < rows_; ++row) {
      const sym::Ex expr = bindings.empty() ? exprs[row] : g.substitute(exprs[row], bindings);
      for (sym::SymbolId s : g.symbols(expr)) {
        if (!flat::isVarSymbol(s)) continue;
        const int var = static_cast<int>(flat::varOfSymbol(s));
        Entry entry{row, -1, Block::Y};
        if (model.varInfo[var].role == VarRole::Unknown) {
          entry.col = model.varInfo[var].unknown;
          entry.block = flat::isDerSymbol(s) ? Block::Yp : Block::Y;
        } else if (auto it = inputColumn.find(var);
                   it != inputColumn.end() && !flat::isDerSymbol(s)) {
          entry.col = it->second;
          entry.block = Block::U;
        } else {
          continue;
        }
        sym::Ex d = g.diff(expr, s);
        if (g.isZero(d)) continue;
        entries_.push_back(entry);
        roots.push_back(d);
      }
    }
    tape_ = sym::Tape::lower(g, roots,
                             [&model](sym::SymbolId s) { return structure::slotOf(model, s); });
  }

  struct Blocks {
    Eigen::MatrixXd dy, dyp, du;
  };
  Blocks at(const OperatingPoint& p) const {
    Blocks b{Eigen::MatrixXd::Zero(rows_, n_), Eigen::MatrixXd::Zero(rows_, n_),
             Eigen::MatrixXd::Zero(rows_, inputs_)};
    std::vector<double> values = evalTape(tape_, p);
    for (std::size_t k = 0; k < entries_.size(); ++k) {
      const Entry& e = entries_[k];
      Eigen::MatrixXd& m = e.block == Block::Y ? b.dy : e.block == Block::Yp ? b.dyp : b.du;
      m(e.row, e.col) += values[k];
    }
    return b;
  }

 private:
  enum class Block { Y, Yp, U };
  struct Entry {
    int row, col;
    Block block;
  };
  int rows_, n_, inputs_;
  std::vector<Entry> entries_;
  sym::Tape tape_;
};

namespace {

// The unknowns whose derivative the residuals read at the point (dynamic state selection
// decides through its coefficients which of the candidates these are).
std::vector<int> statesAt(const Eigen::MatrixXd& dyp) {
  std::vector<int> states;
  for (int k = 0; k < dyp.cols(); ++k) {
    if (dyp.col(k).cwiseAbs().maxCoeff() > 0.0) states.push_back(k);
  }
  return states;
}

std::vector<int> complement(const std::vector<int>& states, int n) {
  std::vector<int> rest;
  for (int k = 0, s = 0; k < n; ++k) {
    if (s < static_cast<int>(states.size()) && states[s] == k) {
      ++s;
    } else {
      rest.push_back(k);
    }
  }
  return rest;
}

Eigen::MatrixXd columns(const Eigen::MatrixXd& m, const std::vector<int>& cols) {
  Eigen::MatrixXd out(m.rows(), static_cast<Eigen::Index>(cols.size()));
  for (std::size_t k = 0; k < cols.size(); ++k)
    out.col(static_cast<Eigen::Index>(k)) = m.col(cols[k]);
  return out;
}

// [F_x' F_z], which must be regular for the DAE to be index 1 at the point.
Eigen::MatrixXd eliminationMatrix(const Partials::Blocks& b, const std::vector<int>& states,
                                  const std::vector<int>& algebraic) {
  Eigen::MatrixXd m(b.dy.rows(), b.dy.cols());
  m << columns(b.dyp, states), columns(b.dy, algebraic);
  return m;
}

// Throws when [F_x' F_z] is singular: the unknowns of a null vector, largest first.
void requireRegular(const CompiledModel& model, const Eigen::FullPivLU<Eigen::MatrixXd>& lu,
                    const std::vector<int>& states, const std::vector<int>& algebraic,
                    double time) {
  if (lu.rank() == lu.rows()) return;
  Eigen::MatrixXd kernel = lu.kernel();
  Eigen::VectorXd v = kernel.col(0);
  std::vector<std::pair<double, std::string>> involved;
  const std::size_t ns = states.size();
  for (Eigen::Index k = 0; k < v.size(); ++k) {
    if (std::abs(v(k)) < 1e-8 * v.cwiseAbs().maxCoeff()) continue;
    const std::size_t i = static_cast<std::size_t>(k);
    const std::string& name =
        model.flat.variables[model.unknownVar[i < ns ? states[i] : algebraic[i - ns]]].name;
    involved.push_back({std::abs(v(k)), i < ns ? "der(" + name + ")" : name});
  }
  std::stable_sort(involved.begin(), involved.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::string names;
  for (std::size_t k = 0; k < involved.size() && k < 8; ++k)
    names += (k ? ", " : "") + involved[k].second;
  throw lang::ModelError(
      model.flat.loc, "the DAE is not index 1 at t = " + lang::shortNumber(time) +
                          ": the derivatives of the " + std::to_string(ns) +
                          " states and the algebraic unknowns cannot be solved from the equations "
                          "there (rank " +
                          std::to_string(lu.rank()) + " of " + std::to_string(lu.rows()) +
                          "); undetermined together: " + names);
}

bool topLevel(const std::string& name) {
  // A dot inside brackets (an index expression) does not count.
  int depth = 0;
  for (char c : name) {
    depth += c == '[' ? 1 : c == ']' ? -1 : 0;
    if (c == '.' && depth == 0) return false;
  }
  return true;
}

int findVariable(const CompiledModel& model, const std::string& option, const std::string& name) {
  int var = model.flat.find(name);
  if (var >= 0) return var;
  std::string near;
  int shown = 0;
  for (const flat::Variable& v : model.flat.variables) {
    if (v.name[0] == '$' || shown == 6) continue;
    if (v.name.find(name) != std::string::npos || name.find(v.name) != std::string::npos) {
      near += (near.empty() ? "" : ", ") + v.name;
      ++shown;
    }
  }
  throw lang::ModelError({}, option + ": the model has no variable '" + name + "'" +
                                 (near.empty() ? "" : "; did you mean: " + near + "?"));
}

}  // namespace

Linearizer::Linearizer(CompiledModel& model, std::vector<int> inputs, std::vector<int> outputs)
    : model_(model), inputs_(std::move(inputs)), outputs_(std::move(outputs)) {
  std::vector<sym::Ex> outputExprs;
  for (int v : outputs_) outputExprs.push_back(model.outputExpr[v]);
  residual_ = std::make_unique<Partials>(model, model.residualExpr, inputs_);
  output_ = std::make_unique<Partials>(model, outputExprs, inputs_);
}

Linearizer::~Linearizer() = default;

void Linearizer::complete(OperatingPoint& point) const {
  const CompiledModel& model = model_;
  const int n = static_cast<int>(model.unknownVar.size());
  point.yp.resize(static_cast<std::size_t>(n), 0.0);
  point.pre.assign(model.flat.variables.size(), 0.0);
  point.relations.assign(model.flat.relations.size(), 0.0);
  point.samples.assign(model.flat.samples.size(), 0.0);
  // pre(v) = v and the relations' literal values, as after an event iteration at the point.
  auto refreshDiscrete = [&] {
    for (int pass = 0; pass < 2; ++pass) {
      std::vector<double> values = evalTape(model.outputTape, point);
      std::copy(values.begin(), values.begin() + static_cast<long>(point.pre.size()),
                point.pre.begin());
    }
    if (!point.relations.empty()) point.relations = evalTape(model.events.relationTape, point);
  };
  refreshDiscrete();
  Partials::Blocks blocks = residual_->at(point);
  const std::vector<int> states = statesAt(blocks.dyp);
  const std::vector<int> algebraic = complement(states, n);
  const std::size_t ns = states.size();
  // Newton on (x', z) with the states held.
  double scaled = 0.0;
  for (int iteration = 0; iteration < 30; ++iteration) {
    if (iteration > 0) blocks = residual_->at(point);
    Eigen::MatrixXd m = eliminationMatrix(blocks, states, algebraic);
    std::vector<double> r = evalTape(model.residualTape, point);
    Eigen::Map<const Eigen::VectorXd> residual(r.data(), n);
    // Each residual in units of its row's largest coefficient.
    scaled = 0.0;
    for (int i = 0; i < n; ++i) {
      double rowScale = m.row(i).cwiseAbs().maxCoeff();
      scaled = std::max(scaled, std::abs(residual(i)) / (rowScale > 0.0 ? rowScale : 1.0));
    }
    if (scaled < 1e-12) break;
    Eigen::FullPivLU<Eigen::MatrixXd> lu(m);
    requireRegular(model, lu, states, algebraic, point.time);
    Eigen::VectorXd step = lu.solve(residual);
    for (std::size_t k = 0; k < ns; ++k) point.yp[states[k]] -= step(static_cast<Eigen::Index>(k));
    for (std::size_t k = 0; k < algebraic.size(); ++k) {
      point.y[algebraic[k]] -= step(static_cast<Eigen::Index>(ns + k));
    }
    refreshDiscrete();
  }
  if (!(scaled < 1e-8)) {
    throw lang::ModelError(
        model.flat.loc,
        "the derivatives and algebraic unknowns at t = " + lang::shortNumber(point.time) +
            " could not be solved from the states (largest scaled residual " +
            lang::shortNumber(scaled) + " after 30 Newton iterations)");
  }
}

LinearModel Linearizer::at(const OperatingPoint& point) const {
  const CompiledModel& model = model_;
  const flat::Model& fm = model.flat;
  const int n = static_cast<int>(model.unknownVar.size());
  Partials::Blocks f = residual_->at(point);
  const std::vector<int> states = statesAt(f.dyp);
  const std::vector<int> algebraic = complement(states, n);
  const Eigen::Index ns = static_cast<Eigen::Index>(states.size()), nz = n - ns;
  const Eigen::Index nu = static_cast<Eigen::Index>(inputs_.size());
  const Eigen::Index ny = static_cast<Eigen::Index>(outputs_.size());
  Eigen::FullPivLU<Eigen::MatrixXd> lu(eliminationMatrix(f, states, algebraic));
  requireRegular(model, lu, states, algebraic, point.time);
  // [dx'; dz] = W [dx; du].
  Eigen::MatrixXd rhs(n, ns + nu);
  rhs << columns(f.dy, states), f.du;
  Eigen::MatrixXd w = -lu.solve(rhs);
  LinearModel lin;
  lin.model = fm.name;
  lin.time = point.time;
  lin.A = w.topLeftCorner(ns, ns);
  lin.B = w.topRightCorner(ns, nu);
  const Eigen::MatrixXd zx = w.bottomLeftCorner(nz, ns), zu = w.bottomRightCorner(nz, nu);
  // y = g(t, y, y', p): chain rule through z and x'.
  Partials::Blocks g = output_->at(point);
  for (int k : algebraic) {
    if (ny > 0 && g.dyp.col(k).cwiseAbs().maxCoeff() != 0.0) {
      throw lang::ModelError(fm.variables[model.unknownVar[k]].loc,
                             "an output reads the derivative of '" +
                                 fm.variables[model.unknownVar[k]].name +
                                 "', which is not a state: choose outputs that do not");
    }
  }
  const Eigen::MatrixXd gxp = columns(g.dyp, states);
  lin.C = columns(g.dy, states) + columns(g.dy, algebraic) * zx + gxp * lin.A;
  lin.D = g.du + columns(g.dy, algebraic) * zu + gxp * lin.B;
  // Names and the operating point.
  for (int k : states) {
    lin.states.push_back(fm.variables[model.unknownVar[k]].name);
    lin.stateValues.push_back(point.y[k]);
    lin.stateDerivatives.push_back(point.yp[k]);
  }
  for (int v : inputs_) {
    lin.inputs.push_back(fm.variables[v].name);
    lin.inputValues.push_back(point.parameters[model.varInfo[v].parameter]);
  }
  std::vector<double> all = evalTape(model.outputTape, point);
  for (int v : outputs_) {
    lin.outputs.push_back(fm.variables[v].name);
    lin.outputValues.push_back(all[v]);
  }
  return lin;
}

void completeOperatingPoint(CompiledModel& model, OperatingPoint& point) {
  Linearizer(model, {}, {}).complete(point);
}

LinearModel linearize(CompiledModel& model, const OperatingPoint& point,
                      const std::vector<int>& inputs, const std::vector<int>& outputs) {
  return Linearizer(model, inputs, outputs).at(point);
}

std::vector<int> topLevelInputs(const CompiledModel& model) {
  std::vector<int> vars;
  for (std::size_t v = 0; v < model.flat.variables.size(); ++v) {
    if (model.varInfo[v].role == VarRole::Input) vars.push_back(static_cast<int>(v));
  }
  return vars;
}

std::vector<int> topLevelOutputs(const CompiledModel& model) {
  std::vector<int> vars;
  for (std::size_t v = 0; v < model.flat.variables.size(); ++v) {
    const flat::Variable& var = model.flat.variables[v];
    if (var.causality == flat::Causality::Output && topLevel(var.name))
      vars.push_back(static_cast<int>(v));
  }
  return vars;
}

std::vector<int> resolveInputs(const CompiledModel& model, const std::vector<std::string>& names,
                               const std::string& option) {
  const flat::Model& fm = model.flat;
  std::vector<int> vars;
  for (const std::string& name : names) {
    const int var = findVariable(model, option, name);
    const flat::Variable& v = fm.variables[var];
    const structure::VarInfo& info = model.varInfo[var];
    if (info.role != VarRole::Input && info.role != VarRole::Parameter) {
      throw lang::ModelError(
          v.loc, option + " " + name + ": '" + name +
                     "' is a variable the model computes, not an input or a parameter; name a "
                     "top-level input or a parameter");
    }
    if (info.role == VarRole::Parameter) {
      if (v.variability == flat::Variability::Constant || v.structural || name[0] == '$') {
        throw lang::ModelError(
            v.loc, option + " " + name + ": '" + name +
                       "' selects equations of the model (a structural parameter) or is a "
                       "constant; it cannot be varied");
      }
      if (model.initial.isDependent(info.parameter) ||
          std::find(model.initial.freeParameters.begin(), model.initial.freeParameters.end(),
                    info.parameter) != model.initial.freeParameters.end()) {
        throw lang::ModelError(
            v.loc, option + " " + name + ": '" + name +
                       "' is solved by the initialisation (fixed = false), not set from outside");
      }
    }
    vars.push_back(var);
  }
  return vars;
}

std::vector<int> resolveOutputs(const CompiledModel& model, const std::vector<std::string>& names) {
  std::vector<int> vars;
  for (const std::string& name : names) vars.push_back(findVariable(model, "--outputs", name));
  return vars;
}

}  // namespace pneumo::control
