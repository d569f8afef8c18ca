#include "engine/structure/unit_check.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <numbers>
#include <numeric>
#include <optional>
#include <tuple>
#include <unordered_map>
#include <unordered_set>

namespace pneumo::units {

using sym::Ex;
using sym::SymbolId;

// --- Checking a flat model ----------------------------------------------------

namespace {

// A dimension or a wildcard (nullopt) that adapts to anything.
using Dim = std::optional<Dimension>;

// Longest equation or subexpression text quoted in a message.
constexpr std::size_t kMaxEquationText = 120;
constexpr std::size_t kMaxExpressionText = 60;

std::string clip(std::string text, std::size_t n) {
  if (text.size() > n) text = text.substr(0, n - 3) + "...";
  return text;
}

// Exponent p/q (q <= 100) of a constant, or nullopt.
std::optional<Rational> toRational(double x) {
  if (!std::isfinite(x) || std::abs(x) > 1000) return std::nullopt;
  for (int q = 1; q <= 100; ++q) {
    double p = std::round(x * q);
    if (std::abs(p / q - x) <= 1e-9 * std::max(1.0, std::abs(x))) {
      return Rational(static_cast<int>(p), q);
    }
  }
  return std::nullopt;
}

class Checker {
 public:
  explicit Checker(const flat::Model& m) : m_(m), g_(m.graph) {}

  std::vector<UnitIssue> run() {
    declarations();
    for (const flat::Equation& eq : m_.equations) equation(eq, "equation ");
    for (const flat::Equation& eq : m_.initialEquations) equation(eq, "initial equation ");
    for (const flat::Assertion& a : m_.assertions) {
      enter(a.loc, a.origin, [&] { return "assert(" + text(a.condition) + ")"; });
      dimOf(a.condition);
    }
    events();
    // In source order (declarations and equations interleave by line).
    std::stable_sort(issues_.begin(), issues_.end(), [](const UnitIssue& a, const UnitIssue& b) {
      auto key = [](const UnitIssue& i) {
        return std::make_tuple(i.loc.file ? i.loc.file->path : std::string(), i.loc.line,
                               i.loc.col);
      };
      return key(a) < key(b);
    });
    return std::move(issues_);
  }

 private:
  // Marks "the whole statement" where a subexpression is expected.
  static constexpr Ex kStatement = static_cast<Ex>(-1);

  struct VarUnit {
    Unit unit;
    Dim dim;                              // nullopt: no unit, a malformed one, or an offset unit
    const UnitDef* offsetUnit = nullptr;  // set for a degC-style unit
  };

  std::string text(Ex e) const {
    return g_.toString(e, [this](SymbolId s) { return m_.symbolName(s); });
  }
  static std::string originOf(const std::string& name) {
    std::size_t dot = name.rfind('.');
    return dot == std::string::npos ? "" : name.substr(0, dot);
  }

  // The statement being checked, for messages; its text is made only when a message needs it.
  void enter(const lang::SourceLoc& loc, const std::string& origin,
             std::function<std::string()> statement) {
    loc_ = loc;
    origin_ = origin;
    makeStatement_ = std::move(statement);
    statement_.reset();
  }
  const std::string& statement() {
    if (!statement_) statement_ = clip(makeStatement_(), kMaxEquationText);
    return *statement_;
  }
  // "'a = b' in comp", the statement as messages name it.
  std::string where() {
    return "'" + statement() + "'" + (origin_.empty() ? "" : " in " + origin_);
  }
  // "'x + y' (equation 'z = x + y' in comp)", or just the statement.
  std::string within(Ex e) {
    if (e == kStatement) return where();
    return "'" + clip(text(e), kMaxExpressionText) + "' (" + kind_ + where() + ")";
  }

  void report(const std::string& message, const std::string& lhs = "",
              const std::string& rhs = "") {
    issues_.push_back({loc_, origin_, statement(), lhs, rhs, message});
  }

  // parseUnit through a cache (a library declares the same few units many times); throws alike.
  Unit parsed(const std::string& text) {
    auto it = parsed_.find(text);
    if (it == parsed_.end()) {
      std::pair<Unit, std::string> p;
      try {
        p.first = parseUnit(text);
      } catch (const UnitSyntaxError& e) {
        p.second = e.what();
      }
      it = parsed_.emplace(text, std::move(p)).first;
    }
    if (!it->second.second.empty()) throw UnitSyntaxError(it->second.second);
    return it->second.first;
  }

  // Units of every variable, displayUnits, bindings and attributes.
  void declarations() {
    vars_.resize(m_.variables.size());
    kind_ = "";
    for (std::size_t i = 0; i < m_.variables.size(); ++i) {
      const flat::Variable& v = m_.variables[i];
      enter(v.loc, originOf(v.name), [&v] { return v.name; });
      VarUnit& vu = vars_[i];
      if (!v.unit.empty()) {
        try {
          vu.unit = parsed(v.unit);
          if (vu.unit.hasOffset) {
            vu.offsetUnit = findUnit(v.unit);
          } else {
            vu.dim = vu.unit.dim;
          }
        } catch (const UnitSyntaxError& e) {
          report("malformed unit \"" + v.unit + "\" of '" + v.name + "': " + e.what());
        }
      }
      if (!v.displayUnit.empty()) {
        try {
          Unit display = parsed(v.displayUnit);
          bool haveUnit = vu.dim || vu.offsetUnit;
          if (haveUnit && !display.dim.sameExponents(vu.unit.dim)) {
            std::string us = describe(vu.unit.dim), ds = describe(display.dim);
            report("displayUnit \"" + v.displayUnit + "\" of '" + v.name +
                       "' does not fit its unit \"" + v.unit + "\": " + v.unit + " is " + us +
                       ", " + v.displayUnit + " is " + ds,
                   us, ds);
          }
        } catch (const UnitSyntaxError& e) {
          report("malformed displayUnit \"" + v.displayUnit + "\" of '" + v.name +
                 "': " + e.what());
        }
      }
    }
    for (std::size_t i = 0; i < m_.variables.size(); ++i) {
      const flat::Variable& v = m_.variables[i];
      if (!vars_[i].dim) continue;
      bool isValue = v.variability == flat::Variability::Parameter ||
                     v.variability == flat::Variability::Constant;
      if (v.binding && isValue) {
        enter(v.loc, originOf(v.name), [&] { return v.name + " = " + text(*v.binding); });
        compare(vars_[i].dim, dimOf(*v.binding), [&](const std::string& ls, const std::string& rs) {
          return "unit mismatch in the value of parameter '" + v.name + "' ('" + statement() +
                 "'): '" + v.name + "' is " + ls + ", its value is " + rs;
        });
      }
      const std::pair<const char*, const std::optional<Ex>*> attributes[] = {
          {"start", &v.start}, {"min", &v.min}, {"max", &v.max}, {"nominal", &v.nominal}};
      // Plain names, not structured bindings: clang 14 cannot capture those in the lambdas.
      for (const auto& attribute : attributes) {
        const char* name = attribute.first;
        const std::optional<Ex>* value = attribute.second;
        if (!*value) continue;
        enter(v.loc, originOf(v.name),
              [&] { return v.name + "(" + name + " = " + text(**value) + ")"; });
        compare(vars_[i].dim, dimOf(**value), [&](const std::string& ls, const std::string& rs) {
          return "unit mismatch in the " + std::string(name) + " value of '" + v.name + "' ('" +
                 statement() + "'): '" + v.name + "' is " + ls + ", its " + name + " value is " +
                 rs;
        });
      }
    }
  }

  void equation(const flat::Equation& eq, const char* kind) {
    enter(eq.loc, eq.origin, [&] { return text(eq.lhs) + " = " + text(eq.rhs); });
    kind_ = kind;
    Dim l = dimOf(eq.lhs), r = dimOf(eq.rhs);
    compare(l, r, [this](const std::string& ls, const std::string& rs) { return sides(ls, rs); });
  }

  // Event relations, when-conditions and when-statements.
  void events() {
    kind_ = "";
    for (const flat::Relation& rel : m_.relations) {
      enter(rel.loc, "",
            [&] { return text(rel.a) + " " + sym::opName(rel.op) + " " + text(rel.b); });
      unify(
          dimOf(rel.a), dimOf(rel.b),
          [&] { return "the operands of '" + std::string(sym::opName(rel.op)) + "'"; }, kStatement);
    }
    for (const flat::WhenClause& when : m_.whenClauses) {
      for (const flat::WhenBranch& branch : when.branches) {
        for (Ex c : branch.conditions) {
          enter(branch.loc, when.origin, [&] { return "when " + text(c); });
          dimOf(c);
        }
        for (const flat::WhenAction& a : branch.actions) {
          if (a.kind == flat::WhenAction::Kind::Assert) {
            enter(a.loc, when.origin, [&] { return "assert(" + text(a.value) + ")"; });
            dimOf(a.value);
            continue;
          }
          if (a.kind != flat::WhenAction::Kind::Assign &&
              a.kind != flat::WhenAction::Kind::Reinit) {
            continue;
          }
          const std::string& name = m_.variables[a.var].name;
          bool reinit = a.kind == flat::WhenAction::Kind::Reinit;
          enter(a.loc, when.origin, [&] {
            return reinit ? "reinit(" + name + ", " + text(a.value) + ")"
                          : name + " = " + text(a.value);
          });
          kind_ = "when-equation ";
          Dim target = symbolDim(flat::valueSymbol(static_cast<std::size_t>(a.var)));
          compare(target, dimOf(a.value),
                  [this](const std::string& ls, const std::string& rs) { return sides(ls, rs); });
          kind_ = "";
        }
      }
    }
  }

  // "unit mismatch in equation 'a = b': left side is ..., right side is ...".
  std::string sides(const std::string& ls, const std::string& rs) {
    return "unit mismatch in " + kind_ + where() + ": left side is " + ls + ", right side is " + rs;
  }

  // Reports two known dimensions that differ; message(ls, rs) words it.
  template <typename Message>
  void compare(const Dim& l, const Dim& r, Message message) {
    if (!l || !r || l->equals(*r)) return;
    std::string ls = describe(*l), rs = describe(*r);
    report(message(ls, rs), ls, rs);
  }

  // The common dimension of two operands of e that must agree; a wildcard after a mismatch.
  // what() names the operands ("the operands of '+'").
  template <typename What>
  Dim unify(const Dim& a, const Dim& b, What what, Ex e) {
    if (!a) return b;
    if (!b || a->equals(*b)) return a;
    std::string as = describe(*a), bs = describe(*b);
    report("unit mismatch in " + within(e) + ": " + what() + " are " + as + " and " + bs, as, bs);
    return std::nullopt;
  }

  // A dimensionless argument of a function; reported otherwise.
  void requireDimensionless(const Dim& a, Ex e, const char* function) {
    if (!a || (a->isDimensionless() && sameScale(a->scale, 1.0))) return;
    std::string as = describe(*a);
    report("unit mismatch in " + within(e) + ": the argument of " + function +
               " must be dimensionless, but it is " + as,
           as, "1");
  }

  // Value of a constant or parameter expression, from the bindings.
  std::optional<double> constantValue(Ex e) const {
    struct NotConstant {};
    int depth = 0;
    std::function<double(SymbolId)> value = [&](SymbolId s) -> double {
      if (!flat::isVarSymbol(s) || flat::isDerSymbol(s) || ++depth > 100) throw NotConstant{};
      const flat::Variable& v = m_.variables[flat::varOfSymbol(s)];
      bool isValue = v.variability == flat::Variability::Parameter ||
                     v.variability == flat::Variability::Constant;
      if (!isValue || !v.binding) throw NotConstant{};
      double x = g_.evaluate(*v.binding, value);
      --depth;
      return x;
    };
    try {
      return g_.evaluate(e, value);
    } catch (const NotConstant&) {
      return std::nullopt;
    }
  }

  Dim symbolDim(SymbolId s) {
    if (s == flat::kTimeSymbol) return Dimension::base(kSecond);
    std::size_t var = 0;
    if (flat::isVarSymbol(s)) {
      var = flat::varOfSymbol(s);
    } else if (flat::isPreSymbol(s)) {
      var = s - flat::kPreBase;
    } else {
      // initial(), event relations and sample(): Boolean.
      return std::nullopt;
    }
    const VarUnit& vu = vars_[var];
    if (vu.offsetUnit) {
      rejectOffset(var);
      return std::nullopt;
    }
    if (!vu.dim) return std::nullopt;
    return flat::isDerSymbol(s) ? *vu.dim / Dimension::base(kSecond) : *vu.dim;
  }

  // A degC-style unit on a variable that an equation uses: reported once per variable.
  void rejectOffset(std::size_t var) {
    if (!offsetReported_.insert(var).second) return;
    const flat::Variable& v = m_.variables[var];
    const UnitDef* u = vars_[var].offsetUnit;
    std::string zero = formatNumber(u->scale * u->offset);
    report("the unit \"" + v.unit + "\" of '" + v.name + "' is an offset unit (0 " + v.unit +
           " = " + zero + " K), so '" + v.name + "' cannot appear in " + kind_ + where() +
           ": sums and products of offset values have no physical meaning; declare unit = \"K\" "
           "and displayUnit = \"" +
           v.unit + "\" instead");
  }

  // Dimension of e; reports the inconsistencies inside it. Each node is computed once per
  // model, operands first (an iterative post-order that stops at computed nodes).
  Dim dimOf(Ex root) {
    if (memo_.empty()) memo_.assign(g_.size(), kUnset);
    std::vector<std::pair<Ex, bool>> stack = {{root, false}};
    while (!stack.empty()) {
      auto [x, expanded] = stack.back();
      if (memo_[x] != kUnset) {
        stack.pop_back();
        continue;
      }
      if (expanded) {
        stack.pop_back();
        memo_[x] = store(node(x));
        continue;
      }
      stack.back().second = true;
      const sym::Node& n = g_.node(x);
      const Ex operands[3] = {n.a, n.b, n.c};
      for (int i = sym::arity(n.op) - 1; i >= 0; --i) {
        if (memo_[operands[i]] == kUnset) stack.emplace_back(operands[i], false);
      }
    }
    return memo(root);
  }

  // Memo entries: an index into dims_, a wildcard, or not computed yet.
  static constexpr int kUnset = -2;
  static constexpr int kWildcard = -1;
  int store(const Dim& d) {
    if (!d) return kWildcard;
    std::array<int, 2 * kBaseCount> key{};
    for (int i = 0; i < kBaseCount; ++i) {
      key[2 * i] = d->exponent[i].num;
      key[2 * i + 1] = d->exponent[i].den;
    }
    auto [it, inserted] = dimIndex_.try_emplace({key, d->scale}, static_cast<int>(dims_.size()));
    if (inserted) dims_.push_back(*d);
    return it->second;
  }
  Dim memo(Ex e) const {
    int k = memo_[e];
    if (k < 0) return std::nullopt;
    return dims_[k];
  }

  // Dimension of one node from its operands' (already known) dimensions.
  Dim node(Ex e) {
    const sym::Node& n = g_.node(e);
    auto operand = [this](Ex x) { return memo(x); };
    auto operands = [&n] { return std::string("the operands of '") + sym::opName(n.op) + "'"; };
    // The op's unit rule (the UNIT column of engine/sym/ops.h).
    switch (sym::opInfo(n.op).unit) {
      case sym::UnitRule::None:
        return std::nullopt;
      case sym::UnitRule::OfSymbol:
        return symbolDim(n.symbol);
      case sym::UnitRule::SameAsOperand:
        return operand(n.a);
      case sym::UnitRule::Dimensionless:
        return Dimension::dimensionless();
      case sym::UnitRule::SameOperands:
        return unify(operand(n.a), operand(n.b), operands, e);
      case sym::UnitRule::SameArguments:
        return unify(
            operand(n.a), operand(n.b),
            [&] { return std::string("the arguments of ") + sym::opName(n.op); }, e);
      case sym::UnitRule::SameArgumentsDimensionless:
        unify(
            operand(n.a), operand(n.b),
            [&] { return std::string("the arguments of ") + sym::opName(n.op); }, e);
        return Dimension::dimensionless();
      case sym::UnitRule::SameHomotopyArguments:
        return unify(
            operand(n.a), operand(n.b),
            [] { return std::string("the actual and simplified arguments of homotopy"); }, e);
      case sym::UnitRule::SameBranches:
        return unify(
            operand(n.b), operand(n.c),
            [] { return std::string("the branches of the if-expression"); }, e);
      case sym::UnitRule::ComparedOperands:
        unify(operand(n.a), operand(n.b), operands, e);
        return std::nullopt;
      case sym::UnitRule::Product: {
        Dim a = operand(n.a), b = operand(n.b);
        if (!a || !b) return std::nullopt;
        return *a * *b;
      }
      case sym::UnitRule::Quotient: {
        Dim a = operand(n.a), b = operand(n.b);
        if (!a || !b) return std::nullopt;
        return *a / *b;
      }
      case sym::UnitRule::Power:
        return power(e, n);
      case sym::UnitRule::SquareRoot: {
        Dim a = operand(n.a);
        if (!a) return std::nullopt;
        return a->pow(Rational(1, 2));
      }
      case sym::UnitRule::DimensionlessArgument:
        requireDimensionless(operand(n.a), e, sym::opName(n.op));
        return Dimension::dimensionless();
    }
    return std::nullopt;
  }

  // base ^ exponent: a constant exponent scales the base's dimension.
  Dim power(Ex e, const sym::Node& n) {
    Dim base = memo(n.a), exponent = memo(n.b);
    if (exponent && !(exponent->isDimensionless() && sameScale(exponent->scale, 1.0))) {
      std::string es = describe(*exponent);
      report("unit mismatch in " + within(e) +
                 ": the exponent of '^' must be dimensionless, but it is " + es,
             es, "1");
      return std::nullopt;
    }
    if (!base) return std::nullopt;
    if (base->isDimensionless() && sameScale(base->scale, 1.0)) return Dimension::dimensionless();
    std::optional<double> value = constantValue(n.b);
    std::optional<Rational> p = value ? toRational(*value) : std::nullopt;
    if (!p) {
      std::string bs = describe(*base);
      report("unit mismatch in " + within(e) + ": the base of '^' is " + bs +
                 ", so the exponent must be a constant (a small fraction), but '" +
                 clip(text(n.b), kMaxExpressionText) + "' is not",
             bs, "1");
      return std::nullopt;
    }
    return base->pow(*p);
  }

  const flat::Model& m_;
  const sym::Graph& g_;
  std::vector<VarUnit> vars_;
  // Parsed unit strings, or their syntax error.
  std::unordered_map<std::string, std::pair<Unit, std::string>> parsed_;
  std::unordered_set<std::size_t> offsetReported_;
  // Dimension of every node (kUnset, kWildcard or an index into dims_), and the distinct ones.
  std::vector<int> memo_;
  std::vector<Dimension> dims_;
  std::map<std::pair<std::array<int, 2 * kBaseCount>, double>, int> dimIndex_;
  std::vector<UnitIssue> issues_;
  lang::SourceLoc loc_;
  std::string origin_;
  std::function<std::string()> makeStatement_;
  std::optional<std::string> statement_;
  // "equation " or "initial equation " while equations are checked, for messages.
  std::string kind_;
};

}  // namespace

std::vector<UnitIssue> checkUnits(const flat::Model& model) { return Checker(model).run(); }

}  // namespace pneumo::units
