#include "engine/structure/unit_algebra.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>

namespace pneumo::units {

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

constexpr double kScaleTolerance = 1e-9;

bool sameScale(double a, double b) {
  return std::abs(a - b) <= kScaleTolerance * std::max(std::abs(a), std::abs(b));
}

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

}  // namespace pneumo::units
