// The derivatives of index reduction: derivative variables der(x), der(der(x)), ..., the
// differentiated equations (chain rule), and start-value guesses for the new variables.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "engine/structure/index_reduction_impl.h"

namespace pneumo::structure::index_detail {

namespace {

std::string times(int n) {
  if (n == 1) return "once";
  if (n == 2) return "twice";
  return std::to_string(n) + " times";
}

// Name of the j-th derivative: der(der(x)).
std::string derivativeName(const std::string& name, int j) {
  std::string out = name;
  for (int k = 0; k < j; ++k) out = "der(" + out + ")";
  return out;
}

// Unit of the j-th time derivative of a quantity in `unit` (Modelica unit syntax).
std::string derivativeUnit(const std::string& unit, int j) {
  if (unit.empty()) return "";
  std::string per = j == 1 ? "/s" : "/s" + std::to_string(j);
  if (unit == "1") return "1" + per;
  if (unit.find('/') == std::string::npos) return unit + per;
  return "(" + unit + ")" + per;
}

}  // namespace

int Reducer::newDerivative(int base, int j) {
  const flat::Variable& b = fm_.variables[base];
  flat::Variable v;
  v.name = derivativeName(b.name, j);
  v.loc = b.loc;
  v.unit = derivativeUnit(b.unit, j);
  v.description = (j == 1 ? "derivative of " : "derivative " + std::to_string(j) + " of ") +
                  b.name + " (index reduction)";
  fm_.variables.push_back(std::move(v));
  VarInfo info;
  info.role = VarRole::Unknown;
  in_.varInfo.push_back(info);
  return static_cast<int>(fm_.variables.size()) - 1;
}

void Reducer::createChains() {
  std::unordered_map<SymbolId, Ex> map;
  for (const ReducedBlock& block : blocks_) {
    for (int v : block.variables) {
      int d = varOrder(v);
      if (d < 1) continue;
      std::vector<int> chain{v};
      for (int j = 1; j <= d; ++j) chain.push_back(newDerivative(v, j));
      map[derSymbol(v)] = g_.symbol(valueSymbol(chain[1]));
      chains_[v] = chain;
    }
  }
  chainPos_.assign(fm_.variables.size(), {-1, -1});
  for (const auto& [base, chain] : chains_) {
    for (std::size_t j = 0; j < chain.size(); ++j)
      chainPos_[chain[j]] = {base, static_cast<int>(j)};
  }
  for (int e : in_.equations) in_.residual[e] = g_.substitute(in_.residual[e], map);
  // The same in what else reads der(x): initial equations, assertions, events.
  auto sub = [&](Ex& e) { e = g_.substitute(e, map); };
  for (flat::Equation& e : fm_.initialEquations) {
    sub(e.lhs);
    sub(e.rhs);
  }
  for (flat::Assertion& a : fm_.assertions) sub(a.condition);
  for (flat::Relation& r : fm_.relations) {
    sub(r.a);
    sub(r.b);
  }
  for (flat::WhenClause& clause : fm_.whenClauses) {
    for (flat::WhenBranch& branch : clause.branches) {
      for (Ex& c : branch.conditions) sub(c);
      for (flat::WhenAction& a : branch.actions) sub(a.value);
    }
  }
}

Ex Reducer::timeDerivative(Ex f, int eq) {
  Ex d = g_.diff(f, kTimeSymbol);
  for (SymbolId s : g_.symbols(f)) {
    if (!isVarSymbol(s) || varOfSymbol(s) >= in_.varInfo.size()) continue;
    int var = static_cast<int>(varOfSymbol(s));
    VarRole role = in_.varInfo[var].role;
    if (role == VarRole::Input) {
      const flat::Equation& e = fm_.equations[eq];
      throw ModelError(
          e.loc,
          "equation '" + equationText(eq) + "'" + (e.origin.empty() ? "" : " in " + e.origin) +
              " has to be differentiated for index reduction, but it depends on the input '" +
              fm_.variables[var].name +
              "', whose derivative is not known; give the input as a function of time, or "
              "connect it through a state (e.g. a first-order filter)");
    }
    if (role != VarRole::Unknown) continue;
    Ex next = 0;
    auto [base, j] = chainPos_[var];
    if (isDerSymbol(s) || (base < 0 && !in_.isState[var]) ||
        (base >= 0 && j + 1 >= static_cast<int>(chains_.at(base).size()))) {
      throw std::logic_error("pneumo internal error: index reduction differentiates " +
                             fm_.symbolName(s) +
                             " beyond the derivatives Pantelides' algorithm created");
    }
    next = base >= 0 ? g_.symbol(valueSymbol(chains_.at(base)[j + 1])) : g_.symbol(derSymbol(var));
    d = g_.add(d, g_.mul(g_.diff(f, s), next));
  }
  return d;
}

int Reducer::addEquation(Ex lhs, Ex rhs, const flat::Equation& like, const std::string& kind) {
  flat::Equation e;
  e.lhs = lhs;
  e.rhs = rhs;
  e.loc = like.loc;
  e.origin = like.origin;
  e.kind = kind;
  fm_.equations.push_back(e);
  in_.residual.push_back(g_.sub(lhs, rhs));
  in_.removed.push_back(false);
  return static_cast<int>(fm_.equations.size()) - 1;
}

void Reducer::differentiate() {
  for (const ReducedBlock& block : blocks_) {
    for (int e : block.equations) {
      int c = eqOrder(e);
      if (c < 1) continue;
      Ex r = in_.residual[e];
      for (int k = 1; k <= c; ++k) {
        r = timeDerivative(r, e);
        flat::Equation like = fm_.equations[e];
        derivatives_[e].push_back(
            addEquation(r, g_.zero(), like, "differentiated " + times(k) + " for index reduction"));
      }
      // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on the chained + here.
      std::string line = "'";
      line += equationText(e);
      line += "' (";
      line += times(c);
      line += ")";
      result_.differentiated.push_back(std::move(line));
      result_.differentiations += c;
    }
  }
}

void Reducer::guessDerivatives() {
  std::vector<int> pending;
  std::unordered_map<int, int> pendingAt;
  for (const ReducedBlock& block : blocks_) {
    for (int v : block.variables) {
      if (!chains_.count(v)) continue;
      const std::vector<int>& chain = chains_.at(v);
      for (std::size_t j = 1; j < chain.size(); ++j) {
        pendingAt[chain[j]] = static_cast<int>(pending.size());
        pending.push_back(chain[j]);
      }
    }
  }
  // Known values: start expressions of the other unknowns, 0 for derivatives, t0 for time.
  std::unordered_map<SymbolId, Ex> known;
  known[kTimeSymbol] = g_.constant(fm_.experiment.startTime.value_or(0.0));
  auto valueOf = [&](SymbolId s) {
    int var = static_cast<int>(varOfSymbol(s));
    if (isDerSymbol(s)) return g_.zero();
    const flat::Variable& v = fm_.variables[var];
    return v.start ? *v.start : g_.zero();
  };
  std::vector<int> eqs;
  for (const ReducedBlock& block : blocks_) {
    for (int e : block.equations) {
      eqs.push_back(e);
      for (int d : derivatives_[e]) eqs.push_back(d);
    }
  }
  // Unguessed derivative variables per equation, and the equations of each.
  std::vector<std::vector<int>> users(pending.size());
  std::vector<int> open(eqs.size(), 0);
  std::vector<int> work;
  for (std::size_t i = 0; i < eqs.size(); ++i) {
    for (SymbolId s : g_.symbols(in_.residual[eqs[i]])) {
      if (!isUnknown(s)) continue;
      auto it = pendingAt.find(static_cast<int>(varOfSymbol(s)));
      if (it == pendingAt.end() || isDerSymbol(s)) {
        if (!known.count(s)) known[s] = valueOf(s);
        continue;
      }
      users[it->second].push_back(static_cast<int>(i));
      ++open[i];
    }
    if (open[i] == 1) work.push_back(static_cast<int>(i));
  }
  std::vector<bool> guessed(pending.size(), false);
  while (!work.empty()) {
    int i = work.back();
    work.pop_back();
    if (open[i] != 1) continue;
    Ex r = in_.residual[eqs[i]];
    int u = -1;
    for (SymbolId s : g_.symbols(r)) {
      auto it = pendingAt.find(static_cast<int>(varOfSymbol(s)));
      if (isUnknown(s) && !isDerSymbol(s) && it != pendingAt.end() && !guessed[it->second])
        u = it->second;
    }
    if (u < 0) continue;
    SymbolId x = valueSymbol(pending[u]);
    // Linear in x with a coefficient that does not vanish at the start.
    Ex c = g_.diff(r, x);
    if (g_.isZero(c) || g_.dependsOn(c, x)) continue;
    Ex guess = g_.substitute(g_.neg(g_.div(g_.substitute(r, {{x, g_.zero()}}), c)), known);
    Ex coefficient = g_.substitute(c, known);
    bool parameters = true;
    for (SymbolId s : g_.symbols(guess))
      parameters = parameters && isVarSymbol(s) && !isUnknown(s) && !isDerSymbol(s);
    double cv = g_.evaluate(coefficient, [this](SymbolId s) { return startValue(s); });
    if (!parameters || !std::isfinite(cv) || std::abs(cv) < 1e-12) continue;
    fm_.variables[pending[u]].start = guess;
    known[x] = guess;
    guessed[u] = true;
    for (int j : users[u]) {
      if (--open[j] == 1) work.push_back(j);
    }
  }
  // Unresolved start values are computed again when used.
  valueState_.clear();
  values_.clear();
}

double Reducer::startValue(SymbolId s) {
  if (s == kTimeSymbol) return fm_.experiment.startTime.value_or(0.0);
  if (!isVarSymbol(s) || varOfSymbol(s) >= fm_.variables.size() || isDerSymbol(s)) return 0.0;
  int var = static_cast<int>(varOfSymbol(s));
  if (static_cast<std::size_t>(var) >= valueState_.size()) {
    valueState_.resize(fm_.variables.size(), 0);
    values_.resize(fm_.variables.size(), 0.0);
  }
  if (valueState_[var] == 2) return values_[var];
  if (valueState_[var] == 1) return 1.0;  // a cycle: any generic value
  valueState_[var] = 1;
  const flat::Variable& v = fm_.variables[var];
  bool isValue = in_.varInfo[var].role != VarRole::Unknown;
  double value = isValue ? 1.0 : 0.0;
  auto eval = [this](Ex e) { return g_.evaluate(e, [this](SymbolId x) { return startValue(x); }); };
  if (isValue && v.binding) {
    value = eval(*v.binding);
  } else if (v.start) {
    value = eval(*v.start);
  }
  if (!std::isfinite(value)) value = 1.0;
  values_[var] = value;
  valueState_[var] = 2;
  return value;
}

double Reducer::genericValue(SymbolId s) {
  double v = startValue(s);
  if (!isUnknown(s)) return v;
  double frac = static_cast<double>((s * 2654435761u) % 1000u) / 1000.0;
  return v + (0.3 + frac) * (1.0 + std::abs(v));
}

}  // namespace pneumo::structure::index_detail
