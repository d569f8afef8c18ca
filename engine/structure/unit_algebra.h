// Unit algebra: rational exponents of the SI base dimensions with a scale
// factor to SI, and the base-unit form of a dimension ("kg.m-1.s-2").
#pragma once

#include <array>
#include <string>

namespace pneumo::units {

// An exponent num/den in lowest terms with den > 0 (sqrt makes halves).
struct Rational {
  int num = 0;
  int den = 1;

  Rational() = default;
  Rational(int n, int d = 1);
  bool isZero() const { return num == 0; }
  bool isInteger() const { return den == 1; }
  friend bool operator==(const Rational&, const Rational&) = default;
  friend Rational operator+(Rational a, Rational b);
  friend Rational operator-(Rational a, Rational b);
  friend Rational operator*(Rational a, Rational b);
  // "2", "-1", "1/2".
  std::string str() const;
};

// The SI base dimensions, in the order they are printed.
enum Base : int { kKilogram = 0, kMetre, kSecond, kAmpere, kKelvin, kMole, kCandela, kBaseCount };
// Symbols of the base units in Base order: kg, m, s, A, K, mol, cd.
const char* baseSymbol(int base);

// A physical dimension: a product of base-unit powers and a scale factor to
// SI (1 unit = scale * product). bar is {kg 1, m -1, s -2} with scale 1e5.
struct Dimension {
  std::array<Rational, kBaseCount> exponent{};
  double scale = 1.0;

  static Dimension dimensionless() { return {}; }
  static Dimension base(int b, int power = 1);
  // True when every exponent is zero (the scale may differ from 1, as for deg).
  bool isDimensionless() const;
  // Same exponents (the scale is not compared).
  bool sameExponents(const Dimension& other) const;
  // Same exponents and the same scale to within 1e-9 relative.
  bool equals(const Dimension& other) const;
  Dimension operator*(const Dimension& other) const;
  Dimension operator/(const Dimension& other) const;
  Dimension pow(Rational p) const;
};

// A parsed unit string. The SI value of a quantity q in this unit is
// dim.scale * (q + offset); offset is non-zero only for degC-style units.
struct Unit {
  Dimension dim;
  double offset = 0.0;
  bool hasOffset = false;
};

// True when two scale factors agree to within 1e-9 relative.
bool sameScale(double a, double b);
// A number in short form: 1e5, 1e-8, 0.0174533, 60.
std::string formatNumber(double x);

// Base-unit form: "kg.m-1.s-2", "1" when dimensionless, the scale in front
// when it is not 1 ("1e5 kg.m-1.s-2").
std::string baseForm(const Dimension& d);

}  // namespace pneumo::units
