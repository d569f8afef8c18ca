#include "engine/structure/initial_problem.h"

#include <algorithm>
#include <functional>
#include <span>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "engine/structure/blt.h"
#include "engine/structure/compiled_model.h"
#include "engine/structure/matching.h"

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

namespace {

// At most this many equations or variables are listed in one message.
constexpr std::size_t kMaxListed = 12;

std::string clip(std::string text) {
  if (text.size() > 120) text = text.substr(0, 117) + "...";
  return text;
}

std::string equationText(const flat::Model& fm, const flat::Equation& e) {
  auto name = [&fm](SymbolId s) { return fm.symbolName(s); };
  return clip(fm.graph.toString(e.lhs, name) + " = " + fm.graph.toString(e.rhs, name));
}

std::string count(std::size_t n, const char* word) {
  return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

// Rewrites homotopy(a, b) as lambda a + (1 - lambda) b below the roots.
std::vector<Ex> blendHomotopy(sym::Graph& g, std::span<const Ex> roots, Ex lambda) {
  std::unordered_map<Ex, Ex> image;
  for (Ex x : g.topoOrder(roots)) {
    const sym::Node n = g.node(x);
    Ex r = x;
    if (n.op == sym::Op::Homotopy) {
      Ex a = image.at(n.a), b = image.at(n.b);
      Ex blend = g.add(g.mul(lambda, a), g.mul(g.sub(g.one(), lambda), b));
      // The ends are exact, so a NaN in the expression weighted by zero does no harm.
      r = g.ifElse(g.make(sym::Op::Eq, lambda, g.zero()), b,
                   g.ifElse(g.make(sym::Op::Eq, lambda, g.one()), a, blend));
    } else if (n.op != sym::Op::Const && n.op != sym::Op::Symbol) {
      const int k = sym::arity(n.op);
      const Ex a = image.at(n.a);
      const Ex b = k >= 2 ? image.at(n.b) : 0;
      const Ex c = k >= 3 ? image.at(n.c) : 0;
      if (a != n.a || b != n.b || c != n.c) {
        // Ops after Homotopy (table lookups) carry more than their operands.
        if (n.op > sym::Op::Homotopy) {
          throw std::invalid_argument(std::string("homotopy() inside '") + sym::opName(n.op) +
                                      "' cannot be blended by the initialisation");
        }
        r = k == 1 ? g.make(n.op, a) : k == 2 ? g.make(n.op, a, b) : g.ifElse(a, b, c);
      }
    }
    image.emplace(x, r);
  }
  std::vector<Ex> out;
  for (Ex root : roots) out.push_back(image.at(root));
  return out;
}

class Builder {
 public:
  explicit Builder(CompiledModel& cm)
      : cm_(cm), fm_(cm.flat), g_(cm.flat.graph), ip_(cm.initial), n_(cm.pattern.n) {}

  void run() {
    ip_ = InitialProblem{};
    if (static_cast<int>(cm_.residualExpr.size()) != n_) {
      ip_.unsupported =
          "pneumo internal error: the compiled model lacks its residual expressions, so the "
          "initialisation cannot be built";
      ip_.unsupportedLoc = fm_.loc;
      return;
    }
    findFreeParameters();
    findDependentParameters();
    std::vector<Ex> rows;
    for (Ex r : cm_.residualExpr) rows.push_back(withParameters(r));
    addInitialEquations();
    addFixedStarts();
    for (const InitialResidual& r : ip_.residuals) rows.push_back(r.expr);
    compileTapes(rows);
  }

 private:
  const flat::Variable& variable(int var) const { return fm_.variables[var]; }
  bool isOwnVar(SymbolId s) const {
    return isVarSymbol(s) && varOfSymbol(s) < fm_.variables.size();
  }

  // Real parameters with fixed = false become unknowns of the initialisation.
  void findFreeParameters() {
    freeIndex_.assign(cm_.parameterVar.size(), -1);
    for (std::size_t slot = 0; slot < cm_.parameterVar.size(); ++slot) {
      const flat::Variable& v = variable(cm_.parameterVar[slot]);
      if (v.variability != flat::Variability::Parameter || !v.fixed || *v.fixed) continue;
      if (v.type != flat::BaseType::Real) {
        throw ModelError(v.loc, "parameter '" + v.name +
                                    "' has fixed = false, which only Real parameters may have "
                                    "(the initialisation computes it by Newton's method)");
      }
      if (v.structural) {
        throw ModelError(
            v.loc,
            "parameter '" + v.name +
                "' has fixed = false but selects equations of the model "
                "(a structural parameter), so its value must be known before the initialisation");
      }
      freeIndex_[slot] = static_cast<int>(ip_.freeParameters.size());
      ip_.freeParameters.push_back(static_cast<int>(slot));
    }
  }

  // Parameters bound to expressions of free ones follow them: their symbols are replaced.
  void findDependentParameters() {
    if (ip_.freeParameters.empty()) return;
    std::size_t np = cm_.parameterVar.size();
    std::vector<int> state(np, 0);  // 0 todo, 1 in progress, 2 independent, 3 dependent
    std::vector<Ex> value(np, 0);
    std::function<bool(int)> dependent = [&](int slot) -> bool {
      if (state[slot] >= 2) return state[slot] == 3;
      const flat::Variable& v = variable(cm_.parameterVar[slot]);
      VarRole role = cm_.varInfo[cm_.parameterVar[slot]].role;
      if (freeIndex_[slot] >= 0 || !v.binding || role != VarRole::Parameter) {
        state[slot] = 2;
        return false;
      }
      if (state[slot] == 1)
        throw ModelError(v.loc, "the value of parameter '" + v.name + "' depends on itself");
      state[slot] = 1;
      bool dep = false;
      std::unordered_map<SymbolId, Ex> map;
      for (SymbolId s : g_.symbols(*v.binding)) {
        if (!isOwnVar(s)) continue;
        int p = cm_.varInfo[varOfSymbol(s)].parameter;
        if (p < 0) continue;
        if (freeIndex_[p] >= 0) {
          dep = true;
        } else if (dependent(p)) {
          dep = true;
          map[s] = value[p];
        }
      }
      if (dep) value[slot] = map.empty() ? *v.binding : g_.substitute(*v.binding, map);
      state[slot] = dep ? 3 : 2;
      return dep;
    };
    for (std::size_t slot = 0; slot < np; ++slot) {
      if (!dependent(static_cast<int>(slot))) continue;
      ip_.dependentSlots.push_back(static_cast<int>(slot));
      ip_.dependentValues.push_back(value[slot]);
      parameterMap_[valueSymbol(cm_.parameterVar[slot])] = value[slot];
    }
  }

  Ex withParameters(Ex e) { return parameterMap_.empty() ? e : g_.substitute(e, parameterMap_); }

  // d/dt of an expression in (t, y, p): the chain rule through the states' derivatives.
  Ex timeDerivative(Ex e, const flat::Equation& eq, int var) {
    Ex d = g_.diff(e, kTimeSymbol);
    for (SymbolId s : g_.symbols(e)) {
      if (!isOwnVar(s)) continue;
      const VarInfo& info = cm_.varInfo[varOfSymbol(s)];
      if (info.role != VarRole::Unknown) continue;
      const flat::Variable& u = variable(static_cast<int>(varOfSymbol(s)));
      if (isDerSymbol(s) || !cm_.differential[info.unknown]) {
        throw ModelError(
            eq.loc,
            "der(" + variable(var).name + ") in an initial equation depends on " +
                (isDerSymbol(s) ? "der(" + u.name + ")"
                                : "the algebraic variable '" + u.name + "'") +
                ", whose derivative is not part of the initialisation; write the initial equation "
                "for a state instead");
      }
      d = g_.add(d, g_.mul(g_.diff(e, s), g_.symbol(derSymbol(varOfSymbol(s)))));
    }
    return d;
  }

  // v = e or pre(v) = e (either way round) for a variable v assigned in a when-clause and e of
  // fixed parameters: v's value before the first event (Modelica 3.6, 8.6: a when-clause that
  // is not active at the initialisation holds v = pre(v)).
  bool addDiscreteStart(const flat::Equation& eq, int index) {
    for (auto [side, other] : {std::pair{eq.lhs, eq.rhs}, std::pair{eq.rhs, eq.lhs}}) {
      const sym::Node& node = g_.node(side);
      if (node.op != sym::Op::Symbol) continue;
      SymbolId s = node.symbol;
      std::size_t var = fm_.variables.size();
      if (flat::isPreSymbol(s)) var = s - flat::kPreBase;
      if (isOwnVar(s) && !isDerSymbol(s)) var = varOfSymbol(s);
      if (var >= fm_.variables.size() || cm_.varInfo[var].role != VarRole::Discrete) continue;
      bool parameters = true;
      for (SymbolId x : g_.symbols(other)) {
        parameters = parameters && isOwnVar(x) && !isDerSymbol(x) &&
                     cm_.varInfo[varOfSymbol(x)].role == VarRole::Parameter &&
                     freeIndex_[cm_.varInfo[varOfSymbol(x)].parameter] < 0;
      }
      if (!parameters) continue;
      for (const DiscreteStart& d : ip_.discreteStarts) {
        if (d.slot != cm_.varInfo[var].parameter) continue;
        throw ModelError(eq.loc,
                         "two initial equations give the value of '" +
                             variable(static_cast<int>(var)).name +
                             "' before the first event; remove one",
                         {{fm_.initialEquations[d.equation].loc, "the other one"}});
      }
      ip_.discreteStarts.push_back({cm_.varInfo[var].parameter, other, index});
      return true;
    }
    return false;
  }

  // Initial equations in (t, y, y', p): aliases and eliminated variables substituted.
  void addInitialEquations() {
    for (std::size_t i = 0; i < fm_.initialEquations.size(); ++i) {
      const flat::Equation& eq = fm_.initialEquations[i];
      if (addDiscreteStart(eq, static_cast<int>(i))) continue;
      Ex r = g_.sub(eq.lhs, eq.rhs);
      std::unordered_map<SymbolId, Ex> map;
      for (SymbolId s : g_.symbols(r)) {
        if (!isOwnVar(s)) continue;
        int var = static_cast<int>(varOfSymbol(s));
        const VarInfo& info = cm_.varInfo[var];
        bool der = isDerSymbol(s);
        if (info.role == VarRole::Alias || info.role == VarRole::Eliminated) {
          map[s] = der ? timeDerivative(cm_.outputExpr[var], eq, var) : cm_.outputExpr[var];
        } else if (der && info.role != VarRole::Unknown) {
          map[s] =
              g_.zero();  // parameters, inputs and discrete variables do not change continuously
        } else if (der && !cm_.differential[info.unknown]) {
          throw ModelError(
              eq.loc,
              "der(" + variable(var).name + ") in an initial equation: '" + variable(var).name +
                  "' is an algebraic variable, whose derivative is not part of the initialisation");
        }
      }
      ip_.residuals.push_back({withParameters(map.empty() ? r : g_.substitute(r, map)),
                               InitialKind::Equation, static_cast<int>(i), -1});
    }
  }

  // var = start for every continuous Real variable with fixed = true.
  void addFixedStarts() {
    for (std::size_t var = 0; var < fm_.variables.size(); ++var) {
      const flat::Variable& v = fm_.variables[var];
      VarRole role = cm_.varInfo[var].role;
      if (!v.fixed || !*v.fixed || v.type != flat::BaseType::Real) continue;
      if (role != VarRole::Unknown && role != VarRole::Alias && role != VarRole::Eliminated)
        continue;
      Ex value = cm_.outputExpr[var];
      Ex start = v.start ? *v.start : g_.zero();
      InitialResidual r{withParameters(g_.sub(value, start)), InitialKind::FixedStart,
                        static_cast<int>(var), -1};
      // A state, or plus or minus one: the start value replaces IDA's fixed initial state.
      const sym::Node* node = &g_.node(value);
      if (node->op == sym::Op::Neg) node = &g_.node(node->a);
      if (node->op == sym::Op::Symbol && isOwnVar(node->symbol) && !isDerSymbol(node->symbol)) {
        const VarInfo& info = cm_.varInfo[varOfSymbol(node->symbol)];
        if (info.role == VarRole::Unknown && cm_.differential[info.unknown])
          r.stateUnknown = info.unknown;
      }
      ip_.residuals.push_back(r);
    }
  }

  // System column of a symbol, or -1 for time, known parameters and event symbols.
  int columnOf(SymbolId s) const {
    if (!isOwnVar(s)) return -1;
    const VarInfo& info = cm_.varInfo[varOfSymbol(s)];
    if (info.role == VarRole::Unknown) return isDerSymbol(s) ? n_ + info.unknown : info.unknown;
    if (info.role == VarRole::Parameter && !isDerSymbol(s) && freeIndex_[info.parameter] >= 0) {
      return 2 * n_ + freeIndex_[info.parameter];
    }
    return -1;
  }
  SymbolId columnSymbol(int col) const {
    if (col < n_) return valueSymbol(cm_.unknownVar[col]);
    if (col < 2 * n_) return derSymbol(cm_.unknownVar[col - n_]);
    return valueSymbol(cm_.parameterVar[ip_.freeParameters[col - 2 * n_]]);
  }

  // Residual and Jacobian tapes, plain and (with homotopy) blended, on one pattern.
  void compileTapes(const std::vector<Ex>& rows) {
    bool homotopy = false;
    for (Ex x : g_.topoOrder(rows)) homotopy = homotopy || g_.node(x).op == sym::Op::Homotopy;
    std::vector<Ex> blended;
    if (homotopy) {
      try {
        blended = blendHomotopy(g_, rows, g_.symbol(kLambdaSymbol));
      } catch (const std::invalid_argument&) {
        homotopy = false;  // no continuation fallback; Newton on the actual model only
      }
    }
    std::vector<Ex> entries, blendedEntries;
    for (std::size_t r = 0; r < rows.size(); ++r) {
      std::vector<SymbolId> syms = g_.symbols(rows[r]);
      if (homotopy) {
        std::vector<SymbolId> more = g_.symbols(blended[r]);
        syms.insert(syms.end(), more.begin(), more.end());
      }
      std::vector<int> cols;
      for (SymbolId s : syms) {
        if (int c = columnOf(s); c >= 0) cols.push_back(c);
      }
      std::sort(cols.begin(), cols.end());
      cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
      for (int c : cols) {
        Ex d = g_.diff(rows[r], columnSymbol(c));
        Ex db = homotopy ? g_.diff(blended[r], columnSymbol(c)) : d;
        if (g_.isZero(d) && g_.isZero(db)) continue;
        ip_.entryRow.push_back(static_cast<int>(r));
        ip_.entryCol.push_back(c);
        entries.push_back(d);
        blendedEntries.push_back(db);
      }
    }
    auto slot = [this](SymbolId s) -> sym::InputSlot {
      if (s == kLambdaSymbol) return {kBankScalars, 1};
      return slotOf(cm_, s);
    };
    ip_.residualTape = sym::Tape::compile(g_, rows, slot);
    ip_.jacobianTape = sym::Tape::compile(g_, entries, slot);
    ip_.hasHomotopy = homotopy;
    if (homotopy) {
      ip_.homotopyResidualTape = sym::Tape::compile(g_, blended, slot);
      ip_.homotopyJacobianTape = sym::Tape::compile(g_, blendedEntries, slot);
    }
  }

  CompiledModel& cm_;
  flat::Model& fm_;
  sym::Graph& g_;
  InitialProblem& ip_;
  int n_;
  std::vector<int> freeIndex_;
  std::unordered_map<SymbolId, Ex> parameterMap_;
};

// Finds an augmenting path from equation e and flips it; false when there is none.
bool augment(const Incidence& inc, Matching& m, int e, std::vector<int>& mark, int stamp) {
  struct Frame {
    int eq;
    std::size_t next;
    int via;  // column that led here (matched to eq before the flip)
  };
  std::vector<Frame> stack{{e, 0, -1}};
  while (!stack.empty()) {
    Frame& f = stack.back();
    if (f.next == inc.adj[f.eq].size()) {
      stack.pop_back();
      continue;
    }
    int c = inc.adj[f.eq][f.next++];
    if (mark[c] == stamp) continue;
    mark[c] = stamp;
    if (m.eqOfVar[c] >= 0) {
      stack.push_back({m.eqOfVar[c], 0, c});
      continue;
    }
    // Free column: every equation on the path takes the column below it.
    for (std::size_t i = stack.size(); i-- > 0;) {
      m.varOfEq[stack[i].eq] = c;
      m.eqOfVar[c] = stack[i].eq;
      c = stack[i].via;
    }
    ++m.size;
    return true;
  }
  return false;
}

}  // namespace

bool InitialProblem::isDependent(int slot) const {
  return std::find(dependentSlots.begin(), dependentSlots.end(), slot) != dependentSlots.end();
}

void buildInitialProblem(CompiledModel& model) { Builder(model).run(); }

std::string initialColumnName(const CompiledModel& model, int column) {
  int n = model.pattern.n;
  if (column < n) return model.flat.variables[model.unknownVar[column]].name;
  if (column < 2 * n) return "der(" + model.flat.variables[model.unknownVar[column - n]].name + ")";
  return model.flat.variables[model.parameterVar[model.initial.freeParameters[column - 2 * n]]]
      .name;
}

Note initialColumnNote(const CompiledModel& model, int column) {
  int n = model.pattern.n;
  if (column >= 2 * n) {
    const flat::Variable& v =
        model.flat.variables[model.parameterVar[model.initial.freeParameters[column - 2 * n]]];
    return {v.loc, "parameter '" + v.name + "' (fixed = false) declared here"};
  }
  const flat::Variable& v = model.flat.variables[model.unknownVar[column % std::max(n, 1)]];
  std::string message = "'";
  message += initialColumnName(model, column);
  message += "': variable '" + v.name + "' declared here";
  return {v.loc, message};
}

// Rows: DAE residuals, initial residuals, then n start rows and n steady rows.
Note initialRowNote(const CompiledModel& model, int row) {
  const flat::Model& fm = model.flat;
  int n = model.pattern.n;
  int numRows = model.initial.numRows(n);
  if (row < n) {
    int origin =
        row < static_cast<int>(model.residualOrigin.size()) ? model.residualOrigin[row] : -1;
    if (origin < 0 || origin >= static_cast<int>(fm.equations.size())) {
      std::string message = "residual ";
      message += std::to_string(row + 1);
      message += " of the DAE (a derived equation)";
      return {fm.loc, message};
    }
    const flat::Equation& e = fm.equations[origin];
    std::string where = e.origin.empty() ? "" : " in " + e.origin;
    if (!e.kind.empty()) where += " (" + e.kind + ")";
    return {e.loc, "equation '" + equationText(fm, e) + "'" + where};
  }
  if (row < numRows) {
    const InitialResidual& r = model.initial.residuals[row - n];
    if (r.kind == InitialKind::Equation) {
      const flat::Equation& e = fm.initialEquations[r.index];
      return {e.loc, "initial equation '" + equationText(fm, e) + "'" +
                         (e.origin.empty() ? "" : " in " + e.origin)};
    }
    const flat::Variable& v = fm.variables[r.index];
    auto name = [&fm](SymbolId s) { return fm.symbolName(s); };
    std::string start = v.start ? fm.graph.toString(*v.start, name) : "0";
    return {v.loc, "'" + v.name + "' has fixed = true: " + v.name + " = " + clip(start) +
                       " (its start value)"};
  }
  int k = (row - numRows) % std::max(n, 1);
  const flat::Variable& v = fm.variables[model.unknownVar[k]];
  if (row - numRows < n) {
    return {
        v.loc,
        "state '" + v.name +
            "' has neither fixed = true nor an initial equation, so it starts at its start value"};
  }
  return {v.loc, "steady state (--init steady): der(" + v.name + ") = 0"};
}

InitialPattern initialPattern(const CompiledModel& model, const InitialStructure& st) {
  const InitialProblem& ip = model.initial;
  const int n = model.pattern.n;
  const int m = st.size();
  std::vector<int> rowPos(static_cast<std::size_t>(ip.numRows(n)), -1);
  std::vector<int> colPos(static_cast<std::size_t>(ip.numColumns(n)), -1);
  for (std::size_t i = 0; i < st.rows.size(); ++i) rowPos[st.rows[i]] = static_cast<int>(i);
  for (int j = 0; j < m; ++j) colPos[st.columns[j]] = j;
  struct Nz {
    int col, row, src;
  };
  std::vector<Nz> nz;
  for (std::size_t k = 0; k < ip.entryRow.size(); ++k) {
    int r = rowPos[ip.entryRow[k]], c = colPos[ip.entryCol[k]];
    if (r >= 0 && c >= 0) nz.push_back({c, r, static_cast<int>(k)});
  }
  int row = static_cast<int>(st.rows.size());
  for (int k : st.startRows) nz.push_back({colPos[k], row++, -1});
  for (int k : st.steadyRows) nz.push_back({colPos[n + k], row++, -1});
  std::sort(nz.begin(), nz.end(), [](const Nz& a, const Nz& b) {
    return a.col != b.col ? a.col < b.col : a.row < b.row;
  });
  InitialPattern p;
  p.colPtr.assign(static_cast<std::size_t>(m) + 1, 0);
  for (const Nz& e : nz) {
    ++p.colPtr[e.col + 1];
    p.rowIdx.push_back(e.row);
    p.colOf.push_back(e.col);
    p.source.push_back(e.src);
  }
  for (int j = 0; j < m; ++j) p.colPtr[j + 1] += p.colPtr[j];
  return p;
}

namespace {

// The over- or under-determined error for the rows of inc under maximum matching m.
ModelError determinacyError(const CompiledModel& model, const InitialStructure& st,
                            const Incidence& inc, const Matching& m,
                            const std::vector<int>& virtualRow, bool steady) {
  const flat::Model& fm = model.flat;
  const int n = model.pattern.n;
  // Competing equations and undetermined unknowns, with their source lines.
  DulmageMendelsohn dm = dulmageMendelsohn(inc, m);
  // Initial equations, start values and steady rows first: the DAE's own equations are context.
  for (std::vector<int>* list : {&dm.overEquations, &dm.underEquations}) {
    std::stable_partition(list->begin(), list->end(), [&](int e) { return virtualRow[e] >= n; });
  }
  auto columnList = [&](const std::vector<int>& cols) {
    std::string names;
    for (std::size_t k = 0; k < cols.size() && k < kMaxListed; ++k) {
      names += (k ? ", " : "") + initialColumnName(model, st.columns[cols[k]]);
    }
    if (cols.size() > kMaxListed) names += ", ...";
    return names;
  };
  bool over = !dm.overEquations.empty(), under = !dm.underVariables.empty();
  std::ostringstream msg;
  std::vector<Note> notes;
  msg << "the initialisation of model '" << fm.name << "' is "
      << (over && under ? "over- and under-determined"
          : over        ? "over-determined"
                        : "under-determined")
      << ": ";
  if (over) {
    if (dm.overVariables.empty()) {
      msg << count(dm.overEquations.size(), "equation")
          << (dm.overEquations.size() == 1 ? " involves" : " involve")
          << " no unknown of the initialisation (only parameters, constants or time)";
    } else {
      msg << count(dm.overEquations.size(), "equation") << " compete for "
          << count(dm.overVariables.size(), "unknown") << " (" << columnList(dm.overVariables)
          << ")";
    }
    for (std::size_t k = 0; k < dm.overEquations.size() && k < kMaxListed; ++k) {
      notes.push_back(initialRowNote(model, virtualRow[dm.overEquations[k]]));
    }
    if (dm.overEquations.size() > kMaxListed) {
      notes.push_back(
          {{}, "... and " + std::to_string(dm.overEquations.size() - kMaxListed) + " more"});
    }
  }
  if (under) {
    if (over) {
      msg << ", and ";
    } else {
      msg << count(inc.numEquations, "equation") << " for " << count(inc.numVariables, "unknown")
          << "; ";
    }
    std::size_t missing = dm.underVariables.size() - dm.underEquations.size();
    if (missing == dm.underVariables.size()) {
      msg << "nothing determines " << columnList(dm.underVariables);
    } else {
      msg << missing << (missing == 1 ? " more equation is" : " more equations are")
          << " needed to determine " << columnList(dm.underVariables);
    }
    for (std::size_t k = 0; k < dm.underVariables.size() && k < kMaxListed; ++k) {
      notes.push_back(initialColumnNote(model, st.columns[dm.underVariables[k]]));
    }
    for (std::size_t k = 0; k < dm.underEquations.size() && k < kMaxListed; ++k) {
      Note note = initialRowNote(model, virtualRow[dm.underEquations[k]]);
      note.message = "involved: " + note.message;
      notes.push_back(note);
    }
  }
  if (steady) msg << " (--init steady sets der(x) = 0 for every state)";
  if (over)
    msg << "; remove an initial equation, or set fixed = false on a start value that another "
           "equation already determines";
  if (under)
    msg << "; add an initial equation, give a start value with fixed = true, or make a parameter "
           "fixed = true";
  return ModelError(fm.loc, msg.str(), notes);
}

// The BLT blocks of the compact system (rows, start rows, steady rows) of a square structure.
std::vector<InitialStructure::Block> causalBlocks(const std::vector<std::vector<int>>& rowAdj,
                                                  const InitialStructure& st,
                                                  const std::vector<int>& compact, int n) {
  Incidence inc;
  for (int r : st.rows) inc.adj.push_back(rowAdj[r]);
  for (int k : st.startRows) inc.adj.push_back({compact[k]});
  for (int k : st.steadyRows) inc.adj.push_back({compact[n + k]});
  inc.numEquations = static_cast<int>(inc.adj.size());
  inc.numVariables = st.size();
  Matching m = maximumMatching(inc);
  std::vector<InitialStructure::Block> blocks;
  for (BltBlock& b : bltDecomposition(inc, m))
    blocks.push_back({std::move(b.equations), std::move(b.variables)});
  return blocks;
}

}  // namespace

InitialStructure analyzeInitial(const CompiledModel& model, bool steady) {
  const InitialProblem& ip = model.initial;
  if (!ip.unsupported.empty()) throw ModelError(ip.unsupportedLoc, ip.unsupported);
  const int n = model.pattern.n;
  const int numRows = ip.numRows(n);
  InitialStructure st;
  // Unknowns: y, the states' derivatives, the free parameters.
  std::vector<int> compact(static_cast<std::size_t>(ip.numColumns(n)), -1);
  auto addColumn = [&](int c) {
    compact[c] = static_cast<int>(st.columns.size());
    st.columns.push_back(c);
  };
  for (int k = 0; k < n; ++k) addColumn(k);
  for (int k = 0; k < n; ++k) {
    if (model.differential[k]) addColumn(n + k);
  }
  for (std::size_t j = 0; j < ip.freeParameters.size(); ++j) addColumn(2 * n + static_cast<int>(j));
  std::vector<std::vector<int>> rowAdj(numRows);
  for (std::size_t k = 0; k < ip.entryRow.size(); ++k) {
    if (compact[ip.entryCol[k]] >= 0) rowAdj[ip.entryRow[k]].push_back(compact[ip.entryCol[k]]);
  }
  // Mandatory rows: F, initial equations, fixed starts (not of states when steady), der(x) = 0.
  std::vector<bool> fixedState(n, false);
  std::vector<int> initialRows;
  for (std::size_t i = 0; i < ip.residuals.size(); ++i) {
    const InitialResidual& r = ip.residuals[i];
    if (steady && r.stateUnknown >= 0) continue;
    if (r.stateUnknown >= 0) fixedState[r.stateUnknown] = true;
    initialRows.push_back(n + static_cast<int>(i));
  }
  // Matched in priority order: the DAE, the steady rows, initial equations, fixed start values.
  // A row that finds no unknown left is structurally redundant with those before it.
  std::stable_partition(initialRows.begin(), initialRows.end(),
                        [&](int r) { return ip.residuals[r - n].kind == InitialKind::Equation; });
  Incidence inc;
  std::vector<int> virtualRow;  // equation of inc -> row in initialRowNote numbering
  for (int r = 0; r < n; ++r) {
    inc.adj.push_back(rowAdj[r]);
    virtualRow.push_back(r);
  }
  if (steady) {
    for (int k = 0; k < n; ++k) {
      if (!model.differential[k]) continue;
      st.steadyRows.push_back(k);
      inc.adj.push_back({compact[n + k]});
      virtualRow.push_back(numRows + n + k);
    }
  }
  inc.numEquations = static_cast<int>(inc.adj.size());
  inc.numVariables = static_cast<int>(st.columns.size());
  Matching m = maximumMatching(inc);
  std::vector<int> mark(st.columns.size(), -1);
  int stamp = 0;
  // Adds row `adj` to inc and augments; false (row removed again) when it finds no unknown.
  auto tryRow = [&](std::vector<int> adj, int virtualNumber, bool keepUnmatched) {
    inc.adj.push_back(std::move(adj));
    m.varOfEq.push_back(-1);
    ++inc.numEquations;
    virtualRow.push_back(virtualNumber);
    if (augment(inc, m, inc.numEquations - 1, mark, stamp++)) return true;
    if (!keepUnmatched) {
      inc.adj.pop_back();
      m.varOfEq.pop_back();
      --inc.numEquations;
      virtualRow.pop_back();
    }
    return false;
  };
  std::vector<int> unmatchedRows;
  for (int r : initialRows) {
    if (!tryRow(rowAdj[r], r, true)) unmatchedRows.push_back(r);
  }
  // Start values for states that nothing else fixes, as far as they are needed.
  if (!steady) {
    for (int k = 0; k < n && m.size < inc.numVariables; ++k) {
      if (!model.differential[k] || fixedState[k]) continue;
      if (tryRow({compact[k]}, numRows + k, false)) st.startRows.push_back(k);
    }
  }
  const bool regular = m.size == inc.numVariables;
  if (!regular || !unmatchedRows.empty()) {
    ModelError error = determinacyError(model, st, inc, m, virtualRow, steady);
    if (!regular) throw error;
    // Every unknown is determined without the unmatched rows: they are checked at the solution.
    st.redundantRows = unmatchedRows;
    st.redundantError = error.message();
    st.redundantNotes = error.notes();
  }
  // The kept rows in their system order.
  for (int r = 0; r < n; ++r) st.rows.push_back(r);
  for (std::size_t i = 0; i < ip.residuals.size(); ++i) {
    int r = n + static_cast<int>(i);
    if (std::find(initialRows.begin(), initialRows.end(), r) == initialRows.end()) continue;
    if (std::find(unmatchedRows.begin(), unmatchedRows.end(), r) != unmatchedRows.end()) continue;
    st.rows.push_back(r);
  }
  st.blocks = causalBlocks(rowAdj, st, compact, n);
  return st;
}

}  // namespace pneumo::structure
