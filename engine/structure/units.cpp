#include "engine/structure/units.h"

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
using sym::Op;
using sym::SymbolId;

// --- Rational exponents ------------------------------------------------------

Rational::Rational(int n, int d) : num(n), den(d) {
  if (den == 0) throw std::invalid_argument("Rational: zero denominator");
  if (den < 0) {
    num = -num;
    den = -den;
  }
  int g = std::gcd(num, den);
  if (g > 1) {
    num /= g;
    den /= g;
  }
}

Rational operator+(Rational a, Rational b) {
  return Rational(a.num * b.den + b.num * a.den, a.den * b.den);
}
Rational operator-(Rational a, Rational b) {
  return Rational(a.num * b.den - b.num * a.den, a.den * b.den);
}
Rational operator*(Rational a, Rational b) { return Rational(a.num * b.num, a.den * b.den); }

std::string Rational::str() const {
  return den == 1 ? std::to_string(num) : std::to_string(num) + "/" + std::to_string(den);
}

// --- Dimensions -------------------------------------------------------------

namespace {

constexpr double kScaleTolerance = 1e-9;

bool sameScale(double a, double b) {
  return std::abs(a - b) <= kScaleTolerance * std::max(std::abs(a), std::abs(b));
}

// A number in short form: 1e5, 1e-8, 0.0174533, 60.
std::string formatNumber(double x) {
  // Powers of ten as 1eN.
  double decade = std::round(std::log10(std::abs(x)));
  if (x > 0 && std::abs(decade) >= 3 && sameScale(x, std::pow(10.0, decade))) {
    return "1e" + std::to_string(static_cast<int>(decade));
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  std::string s = buf;
  std::size_t e = s.find('e');
  if (e == std::string::npos) return s;
  std::string mantissa = s.substr(0, e), exponent = s.substr(e + 1);
  bool negative = exponent[0] == '-';
  std::size_t digits = exponent.find_first_not_of("+-0");
  return mantissa + "e" + (negative ? "-" : "") +
         (digits == std::string::npos ? "0" : exponent.substr(digits));
}

}  // namespace

const char* baseSymbol(int base) {
  static constexpr const char* kSymbols[kBaseCount] = {"kg", "m", "s", "A", "K", "mol", "cd"};
  return kSymbols[base];
}

Dimension Dimension::base(int b, int power) {
  Dimension d;
  d.exponent[b] = Rational(power);
  return d;
}

bool Dimension::isDimensionless() const {
  for (const Rational& r : exponent) {
    if (!r.isZero()) return false;
  }
  return true;
}

bool Dimension::sameExponents(const Dimension& other) const { return exponent == other.exponent; }

bool Dimension::equals(const Dimension& other) const {
  return sameExponents(other) && sameScale(scale, other.scale);
}

Dimension Dimension::operator*(const Dimension& other) const {
  Dimension d;
  for (int i = 0; i < kBaseCount; ++i) d.exponent[i] = exponent[i] + other.exponent[i];
  d.scale = scale * other.scale;
  return d;
}

Dimension Dimension::operator/(const Dimension& other) const {
  Dimension d;
  for (int i = 0; i < kBaseCount; ++i) d.exponent[i] = exponent[i] - other.exponent[i];
  d.scale = scale / other.scale;
  return d;
}

Dimension Dimension::pow(Rational p) const {
  Dimension d;
  for (int i = 0; i < kBaseCount; ++i) d.exponent[i] = exponent[i] * p;
  d.scale = std::pow(scale, static_cast<double>(p.num) / p.den);
  return d;
}

// --- Unit tables -------------------------------------------------------------

namespace {

// Exponents in Base order (kg, m, s, A, K, mol, cd).
using Exps = std::array<int, kBaseCount>;

struct UnitDef {
  const char* symbol;
  Exps exps;
  double scale;
  bool prefixable;
  double offset;  // non-zero for offset units
};

constexpr double kPi = std::numbers::pi;

// The units a unit string may name. kg is the prefix k on g.
const std::vector<UnitDef>& unitTable() {
  static const std::vector<UnitDef> table = {
      // SI base units.
      {"g", {1, 0, 0, 0, 0, 0, 0}, 1e-3, true, 0},
      {"m", {0, 1, 0, 0, 0, 0, 0}, 1, true, 0},
      {"s", {0, 0, 1, 0, 0, 0, 0}, 1, true, 0},
      {"A", {0, 0, 0, 1, 0, 0, 0}, 1, true, 0},
      {"K", {0, 0, 0, 0, 1, 0, 0}, 1, true, 0},
      {"mol", {0, 0, 0, 0, 0, 1, 0}, 1, true, 0},
      {"cd", {0, 0, 0, 0, 0, 0, 1}, 1, true, 0},
      // SI derived units (rad and sr are dimensionless).
      {"rad", {0, 0, 0, 0, 0, 0, 0}, 1, true, 0},
      {"sr", {0, 0, 0, 0, 0, 0, 0}, 1, true, 0},
      {"Hz", {0, 0, -1, 0, 0, 0, 0}, 1, true, 0},
      {"N", {1, 1, -2, 0, 0, 0, 0}, 1, true, 0},
      {"Pa", {1, -1, -2, 0, 0, 0, 0}, 1, true, 0},
      {"J", {1, 2, -2, 0, 0, 0, 0}, 1, true, 0},
      {"W", {1, 2, -3, 0, 0, 0, 0}, 1, true, 0},
      {"C", {0, 0, 1, 1, 0, 0, 0}, 1, true, 0},
      {"V", {1, 2, -3, -1, 0, 0, 0}, 1, true, 0},
      {"F", {-1, -2, 4, 2, 0, 0, 0}, 1, true, 0},
      {"Ohm", {1, 2, -3, -2, 0, 0, 0}, 1, true, 0},
      {"ohm", {1, 2, -3, -2, 0, 0, 0}, 1, true, 0},
      {"S", {-1, -2, 3, 2, 0, 0, 0}, 1, true, 0},
      {"Wb", {1, 2, -2, -1, 0, 0, 0}, 1, true, 0},
      {"T", {1, 0, -2, -1, 0, 0, 0}, 1, true, 0},
      {"H", {1, 2, -2, -2, 0, 0, 0}, 1, true, 0},
      {"lm", {0, 0, 0, 0, 0, 0, 1}, 1, true, 0},
      {"lx", {0, -2, 0, 0, 0, 0, 1}, 1, true, 0},
      {"Bq", {0, 0, -1, 0, 0, 0, 0}, 1, true, 0},
      {"Gy", {0, 2, -2, 0, 0, 0, 0}, 1, true, 0},
      {"Sv", {0, 2, -2, 0, 0, 0, 0}, 1, true, 0},
      {"kat", {0, 0, -1, 0, 0, 1, 0}, 1, true, 0},
      // Units accepted for use with the SI.
      {"min", {0, 0, 1, 0, 0, 0, 0}, 60, false, 0},
      {"h", {0, 0, 1, 0, 0, 0, 0}, 3600, false, 0},
      {"d", {0, 0, 1, 0, 0, 0, 0}, 86400, false, 0},
      {"l", {0, 3, 0, 0, 0, 0, 0}, 1e-3, true, 0},
      {"L", {0, 3, 0, 0, 0, 0, 0}, 1e-3, true, 0},
      {"bar", {1, -1, -2, 0, 0, 0, 0}, 1e5, true, 0},
      {"t", {1, 0, 0, 0, 0, 0, 0}, 1e3, false, 0},
      {"deg", {0, 0, 0, 0, 0, 0, 0}, kPi / 180, false, 0},
      {"rev", {0, 0, 0, 0, 0, 0, 0}, 2 * kPi, false, 0},
      {"rpm", {0, 0, -1, 0, 0, 0, 0}, 2 * kPi / 60, false, 0},
      {"eV", {1, 2, -2, 0, 0, 0, 0}, 1.602176634e-19, true, 0},
      // Offset units: display only (K = scale * (value + offset)).
      {"degC", {0, 0, 0, 0, 1, 0, 0}, 1, false, 273.15},
      {"degF", {0, 0, 0, 0, 1, 0, 0}, 5.0 / 9.0, false, 459.67},
  };
  return table;
}

struct Prefix {
  const char* symbol;
  double factor;
};

const std::vector<Prefix>& prefixTable() {
  static const std::vector<Prefix> table = {
      {"Y", 1e24},  {"Z", 1e21},  {"E", 1e18},  {"P", 1e15},  {"T", 1e12},
      {"G", 1e9},   {"M", 1e6},   {"k", 1e3},   {"h", 1e2},   {"da", 1e1},
      {"d", 1e-1},  {"c", 1e-2},  {"m", 1e-3},  {"u", 1e-6},  {"n", 1e-9},
      {"p", 1e-12}, {"f", 1e-15}, {"a", 1e-18}, {"z", 1e-21}, {"y", 1e-24},
  };
  return table;
}

const UnitDef* findUnit(std::string_view symbol) {
  for (const UnitDef& u : unitTable()) {
    if (symbol == u.symbol) return &u;
  }
  return nullptr;
}

Dimension dimensionOf(const UnitDef& u, double factor = 1.0) {
  Dimension d;
  for (int i = 0; i < kBaseCount; ++i) d.exponent[i] = Rational(u.exps[i]);
  d.scale = u.scale * factor;
  return d;
}

// --- Parser ------------------------------------------------------------------

bool isUnitChar(char c) {
  return !(std::isdigit(static_cast<unsigned char>(c)) || c == '+' || c == '-' || c == '.' ||
           c == '/' || c == '(' || c == ')' || std::isspace(static_cast<unsigned char>(c)));
}

// Recursive descent over the grammar of Modelica 19.1 (liberal only in
// allowing a parenthesised group anywhere a factor may stand).
class Parser {
 public:
  explicit Parser(std::string_view text) : s_(text) {}

  Unit parse() {
    if (s_.empty()) fail("empty unit string (write \"1\" for a dimensionless quantity)");
    for (std::size_t i = 0; i < s_.size(); ++i) {
      if (std::isspace(static_cast<unsigned char>(s_[i]))) {
        fail("spaces are not allowed in a unit string (at character " + std::to_string(i + 1) +
             ")");
      }
    }
    Dimension d = expression();
    if (pos_ < s_.size()) unexpected();
    Unit u;
    u.dim = d;
    if (offsetUnit_) {
      // An offset unit must be the whole string.
      if (s_ != offsetUnit_->symbol) {
        fail(std::string("the offset unit '") + offsetUnit_->symbol +
             "' must stand alone (no prefix, exponent, product or quotient)");
      }
      u.offset = offsetUnit_->offset;
      u.hasOffset = true;
    }
    return u;
  }

 private:
  [[noreturn]] void fail(const std::string& message) { throw UnitSyntaxError(message); }
  [[noreturn]] void unexpected() {
    if (pos_ >= s_.size()) fail("unexpected end of the unit string");
    char c = s_[pos_];
    std::string where = " at character " + std::to_string(pos_ + 1);
    if (std::isdigit(static_cast<unsigned char>(c))) {
      fail(std::string("unexpected '") + c + "'" + where +
           " (an exponent follows its unit, as in m2 or s-1)");
    }
    fail(std::string("unexpected '") + c + "'" + where);
  }
  bool at(char c) const { return pos_ < s_.size() && s_[pos_] == c; }

  // numerator [ "/" denominator ]
  Dimension expression() {
    Dimension num;
    if (at('1') && (pos_ + 1 == s_.size() || s_[pos_ + 1] == '/' || s_[pos_ + 1] == ')')) {
      ++pos_;
    } else {
      num = factor();
      while (at('.')) {
        ++pos_;
        num = num * factor();
      }
    }
    if (!at('/')) return num;
    ++pos_;
    Dimension den = factor();
    if (at('.')) {
      fail("'.' after a denominator is ambiguous (at character " + std::to_string(pos_ + 1) +
           "): write a/(b.c) or a.c/b");
    }
    if (at('/')) {
      fail("a second '/' needs parentheses (at character " + std::to_string(pos_ + 1) +
           "): write a/(b.c)");
    }
    return num / den;
  }

  // "(" expression ")" | operand [ exponent ]
  Dimension factor() {
    if (at('(')) {
      std::size_t open = pos_++;
      Dimension d = expression();
      if (!at(')')) {
        if (pos_ >= s_.size()) {
          fail("missing ')' for the '(' at character " + std::to_string(open + 1));
        }
        unexpected();
      }
      ++pos_;
      return d;
    }
    std::size_t start = pos_;
    while (pos_ < s_.size() && isUnitChar(s_[pos_])) ++pos_;
    if (pos_ == start) {
      if (pos_ >= s_.size()) fail("expected a unit at the end of the unit string");
      unexpected();
    }
    Dimension d = operand(s_.substr(start, pos_ - start));
    if (at('+') || at('-') ||
        (pos_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[pos_])))) {
      bool negative = at('-');
      if (at('+') || at('-')) ++pos_;
      std::size_t digits = pos_;
      while (pos_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[pos_]))) ++pos_;
      if (pos_ == digits) {
        fail("expected digits after the sign of an exponent (at character " +
             std::to_string(digits) + ")");
      }
      if (pos_ - digits > 3) {
        fail("exponent too large (at character " + std::to_string(digits + 1) + ")");
      }
      int e = std::stoi(std::string(s_.substr(digits, pos_ - digits)));
      d = d.pow(Rational(negative ? -e : e));
    }
    return d;
  }

  // A unit symbol, possibly with a prefix: the whole symbol is tried first (m, min, Pa, cd).
  Dimension operand(std::string_view symbol) {
    if (const UnitDef* u = findUnit(symbol)) {
      if (u->offset != 0) offsetUnit_ = u;
      return dimensionOf(*u);
    }
    const UnitDef* unprefixable = nullptr;
    for (const Prefix& p : prefixTable()) {
      std::string_view ps = p.symbol;
      if (symbol.size() <= ps.size() || symbol.substr(0, ps.size()) != ps) continue;
      const UnitDef* u = findUnit(symbol.substr(ps.size()));
      if (!u) continue;
      if (u->prefixable) return dimensionOf(*u, p.factor);
      unprefixable = u;
    }
    std::string hint =
        unprefixable ? std::string(" (the unit '") + unprefixable->symbol + "' takes no prefix)"
                     : "";
    fail("unknown unit '" + std::string(symbol) + "'" + hint);
  }

  std::string_view s_;
  std::size_t pos_ = 0;
  const UnitDef* offsetUnit_ = nullptr;
};

}  // namespace

Unit parseUnit(std::string_view text) { return Parser(text).parse(); }

// --- Formatting --------------------------------------------------------------

std::string baseForm(const Dimension& d) {
  std::string out;
  for (int i = 0; i < kBaseCount; ++i) {
    const Rational& r = d.exponent[i];
    if (r.isZero()) continue;
    if (!out.empty()) out += ".";
    out += baseSymbol(i);
    if (r == Rational(1)) continue;
    out += r.isInteger() ? r.str() : "^(" + r.str() + ")";
  }
  bool unitScale = sameScale(d.scale, 1.0);
  if (out.empty()) return unitScale ? "1" : formatNumber(d.scale);
  return unitScale ? out : formatNumber(d.scale) + " " + out;
}

namespace {

// A named unit that equals d, perhaps times a power of s ("Pa", "Pa.s-1", "kPa", "bar"), or "".
std::string namedForm(const Dimension& d) {
  static const char* kNamed[] = {"N",   "Pa", "J",  "W", "C", "V",   "F",
                                 "Ohm", "S",  "Wb", "T", "H", "bar", "l"};
  static const char* kOthers[] = {"min", "h", "d", "deg", "g", "m", "s", "A", "K", "mol", "cd"};
  static const char* kPrefixes[] = {"", "k", "M", "G", "m", "u", "n"};
  auto candidate = [](const char* symbol, const char* prefix) -> std::optional<Dimension> {
    const UnitDef* u = findUnit(symbol);
    if (*prefix && !u->prefixable) return std::nullopt;
    double factor = 1.0;
    for (const Prefix& p : prefixTable()) {
      if (std::string_view(p.symbol) == prefix) factor = p.factor;
    }
    return dimensionOf(*u, factor);
  };
  // An exact match, derived units first; prefixes only for a scale other than 1.
  bool unitScale = sameScale(d.scale, 1.0);
  for (const char* prefix : kPrefixes) {
    if (*prefix && unitScale) break;
    for (const char* symbol : kNamed) {
      if (auto c = candidate(symbol, prefix); c && d.equals(*c)) {
        return std::string(prefix) + symbol;
      }
    }
    for (const char* symbol : kOthers) {
      if (std::string_view(symbol) == "g" && !*prefix) continue;
      if (auto c = candidate(symbol, prefix); c && d.equals(*c)) {
        return std::string(prefix) + symbol;
      }
    }
  }
  // A derived unit times s, s-1, s2 or s-2.
  for (int k : {-1, 1, -2, 2}) {
    for (const char* prefix : kPrefixes) {
      if (*prefix && unitScale) break;
      for (const char* symbol : kNamed) {
        auto c = candidate(symbol, prefix);
        if (c && d.equals(*c * Dimension::base(kSecond, k))) {
          return std::string(prefix) + symbol + ".s" + (k == 1 ? "" : std::to_string(k));
        }
      }
    }
  }
  return "";
}

}  // namespace

std::string describe(const Dimension& d) {
  std::string base = baseForm(d);
  std::string named = namedForm(d);
  if (named.empty() || named == base) return base;
  return named + " (" + base + ")";
}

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
    switch (n.op) {
      case Op::Const:
        return std::nullopt;
      case Op::Symbol:
        return symbolDim(n.symbol);
      case Op::Neg:
      case Op::Abs:
      case Op::Floor:
      case Op::Ceil:
        return operand(n.a);
      case Op::Sign:
        return Dimension::dimensionless();
      case Op::Add:
      case Op::Sub:
        return unify(operand(n.a), operand(n.b), operands, e);
      case Op::Min:
      case Op::Max:
      case Op::PositiveMax:
        return unify(
            operand(n.a), operand(n.b),
            [&] { return std::string("the arguments of ") + sym::opName(n.op); }, e);
      case Op::Homotopy:
        return unify(
            operand(n.a), operand(n.b),
            [] { return std::string("the actual and simplified arguments of homotopy"); }, e);
      case Op::IfElse:
        return unify(
            operand(n.b), operand(n.c),
            [] { return std::string("the branches of the if-expression"); }, e);
      case Op::Lt:
      case Op::Le:
      case Op::Gt:
      case Op::Ge:
      case Op::Eq:
      case Op::Ne:
        unify(operand(n.a), operand(n.b), operands, e);
        return std::nullopt;
      case Op::And:
      case Op::Or:
      case Op::Not:
        return std::nullopt;
      case Op::Mul: {
        Dim a = operand(n.a), b = operand(n.b);
        if (!a || !b) return std::nullopt;
        return *a * *b;
      }
      case Op::Div: {
        Dim a = operand(n.a), b = operand(n.b);
        if (!a || !b) return std::nullopt;
        return *a / *b;
      }
      case Op::Pow:
        return power(e, n);
      case Op::Sqrt: {
        Dim a = operand(n.a);
        if (!a) return std::nullopt;
        return a->pow(Rational(1, 2));
      }
      case Op::Atan2:
        unify(
            operand(n.a), operand(n.b), [] { return std::string("the arguments of atan2"); }, e);
        return Dimension::dimensionless();
      case Op::Exp:
      case Op::Log:
      case Op::Log10:
      case Op::Sin:
      case Op::Cos:
      case Op::Tan:
      case Op::Asin:
      case Op::Acos:
      case Op::Atan:
      case Op::Sinh:
      case Op::Cosh:
      case Op::Tanh:
        requireDimensionless(operand(n.a), e, sym::opName(n.op));
        return Dimension::dimensionless();
      default:
        // Table lookups (their data carry no units) and any later op: a wildcard.
        return std::nullopt;
    }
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
