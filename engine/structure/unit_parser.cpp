#include "engine/structure/unit_parser.h"

#include <cctype>
#include <cmath>
#include <numbers>
#include <optional>
#include <vector>

namespace pneumo::units {

// --- Unit tables -------------------------------------------------------------

namespace {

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

const UnitDef* findUnit(std::string_view symbol) {
  for (const UnitDef& u : unitTable()) {
    if (symbol == u.symbol) return &u;
  }
  return nullptr;
}

// --- Naming a dimension --------------------------------------------------------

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

}  // namespace pneumo::units
