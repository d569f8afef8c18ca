// Unit strings: parsing into SI base dimensions with a scale (prefixes,
// exponents, parentheses, derived and non-SI units, offset units), the
// algebra of dimensions, readable forms, and errors for malformed strings.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "engine/structure/unit_parser.h"

namespace pneumo::units {
namespace {

// The dimension kg^a m^b s^c A^d K^e with scale.
Dimension dim(int kg, int m, int s, int A = 0, int K = 0, double scale = 1.0) {
  Dimension d;
  d.exponent[kKilogram] = Rational(kg);
  d.exponent[kMetre] = Rational(m);
  d.exponent[kSecond] = Rational(s);
  d.exponent[kAmpere] = Rational(A);
  d.exponent[kKelvin] = Rational(K);
  d.scale = scale;
  return d;
}

// parseUnit(text) equals d (exponents and scale).
void expectUnit(const std::string& text, const Dimension& d) {
  SCOPED_TRACE("unit \"" + text + "\"");
  Unit u = parseUnit(text);
  EXPECT_TRUE(u.dim.sameExponents(d)) << baseForm(u.dim) << " vs " << baseForm(d);
  EXPECT_NEAR(u.dim.scale / d.scale, 1.0, 1e-12) << u.dim.scale << " vs " << d.scale;
  EXPECT_FALSE(u.hasOffset);
}

// parseUnit(text) throws UnitSyntaxError whose message contains phrase.
void expectSyntaxError(const std::string& text, const std::string& phrase) {
  SCOPED_TRACE("unit \"" + text + "\"");
  try {
    parseUnit(text);
    ADD_FAILURE() << "expected a UnitSyntaxError";
  } catch (const UnitSyntaxError& e) {
    EXPECT_NE(std::string(e.what()).find(phrase), std::string::npos) << e.what();
  }
}

TEST(Rational, NormalisesAndComputes) {
  EXPECT_EQ(Rational(2, 4), Rational(1, 2));
  EXPECT_EQ(Rational(3, -6), Rational(-1, 2));
  EXPECT_EQ(Rational(1, 2) + Rational(1, 2), Rational(1));
  EXPECT_EQ(Rational(1, 3) - Rational(1, 2), Rational(-1, 6));
  EXPECT_EQ(Rational(-2) * Rational(1, 2), Rational(-1));
  EXPECT_EQ(Rational(3, 2).str(), "3/2");
  EXPECT_EQ(Rational(-2).str(), "-2");
  EXPECT_THROW(Rational(1, 0), std::invalid_argument);
}

TEST(UnitParse, BaseUnits) {
  expectUnit("m", dim(0, 1, 0));
  expectUnit("kg", dim(1, 0, 0));
  expectUnit("s", dim(0, 0, 1));
  expectUnit("A", dim(0, 0, 0, 1));
  expectUnit("K", dim(0, 0, 0, 0, 1));
  Unit mol = parseUnit("mol");
  EXPECT_EQ(mol.dim.exponent[kMole], Rational(1));
  Unit cd = parseUnit("cd");
  EXPECT_EQ(cd.dim.exponent[kCandela], Rational(1));
}

TEST(UnitParse, DimensionlessOne) {
  Unit one = parseUnit("1");
  EXPECT_TRUE(one.dim.isDimensionless());
  EXPECT_DOUBLE_EQ(one.dim.scale, 1.0);
  expectUnit("1/s", dim(0, 0, -1));
  expectUnit("rad", dim(0, 0, 0));
  expectUnit("rad/s", dim(0, 0, -1));
}

TEST(UnitParse, Prefixes) {
  expectUnit("mm", dim(0, 1, 0, 0, 0, 1e-3));
  expectUnit("km", dim(0, 1, 0, 0, 0, 1e3));
  expectUnit("um", dim(0, 1, 0, 0, 0, 1e-6));
  expectUnit("nm", dim(0, 1, 0, 0, 0, 1e-9));
  expectUnit("g", dim(1, 0, 0, 0, 0, 1e-3));
  expectUnit("mg", dim(1, 0, 0, 0, 0, 1e-6));
  expectUnit("kPa", dim(1, -1, -2, 0, 0, 1e3));
  expectUnit("MPa", dim(1, -1, -2, 0, 0, 1e6));
  expectUnit("hPa", dim(1, -1, -2, 0, 0, 1e2));
  expectUnit("GW", dim(1, 2, -3, 0, 0, 1e9));
  expectUnit("dam", dim(0, 1, 0, 0, 0, 10));
  expectUnit("dm3", dim(0, 3, 0, 0, 0, 1e-3));
  expectUnit("cm2", dim(0, 2, 0, 0, 0, 1e-4));
  expectUnit("ms", dim(0, 0, 1, 0, 0, 1e-3));
  expectUnit("mbar", dim(1, -1, -2, 0, 0, 100));
  expectUnit("ml", dim(0, 3, 0, 0, 0, 1e-6));
  expectUnit("mA", dim(0, 0, 0, 1, 0, 1e-3));
  expectUnit("kmol/s", [] {
    Dimension d = dim(0, 0, -1, 0, 0, 1e3);
    d.exponent[kMole] = Rational(1);
    return d;
  }());
  expectUnit("Ym", dim(0, 1, 0, 0, 0, 1e24));
  expectUnit("ys", dim(0, 0, 1, 0, 0, 1e-24));
}

TEST(UnitParse, WholeSymbolsWinOverPrefixes) {
  // m is metre (not milli-nothing), min is minute, Pa pascal, cd candela, h hour, d day.
  expectUnit("min", dim(0, 0, 1, 0, 0, 60));
  expectUnit("h", dim(0, 0, 1, 0, 0, 3600));
  expectUnit("d", dim(0, 0, 1, 0, 0, 86400));
  expectUnit("T", dim(1, 0, -2, -1));
  expectUnit("Gy", dim(0, 2, -2));
}

TEST(UnitParse, Exponents) {
  expectUnit("m2", dim(0, 2, 0));
  expectUnit("m3", dim(0, 3, 0));
  expectUnit("s-1", dim(0, 0, -1));
  expectUnit("s-2", dim(0, 0, -2));
  expectUnit("m+2", dim(0, 2, 0));
  expectUnit("kg.m-1.s-2", dim(1, -1, -2));
  expectUnit("m/s2", dim(0, 1, -2));
  // The exponent applies to the prefixed unit: km2 = (1e3 m)^2.
  expectUnit("km2", dim(0, 2, 0, 0, 0, 1e6));
  expectUnit("mm3", dim(0, 3, 0, 0, 0, 1e-9));
}

TEST(UnitParse, ProductsQuotientsAndParentheses) {
  expectUnit("N.m", dim(1, 2, -2));
  expectUnit("kg/s", dim(1, 0, -1));
  expectUnit("kg/m3", dim(1, -3, 0));
  expectUnit("J/(kg.K)", dim(0, 2, -2, 0, -1));
  expectUnit("m3/(s.Pa)", dim(-1, 4, 1));
  expectUnit("N.s/m", dim(1, 0, -1));
  expectUnit("(kg.m)/s", dim(1, 1, -1));
  expectUnit("W/(m2.K)", dim(1, 0, -3, 0, -1));
  expectUnit("1/(s.K)", dim(0, 0, -1, 0, -1));
  expectUnit("kg/(m/s)", dim(1, -1, 1));
  expectUnit("((m))", dim(0, 1, 0));
}

TEST(UnitParse, DerivedUnits) {
  expectUnit("N", dim(1, 1, -2));
  expectUnit("Pa", dim(1, -1, -2));
  expectUnit("J", dim(1, 2, -2));
  expectUnit("W", dim(1, 2, -3));
  expectUnit("Hz", dim(0, 0, -1));
  expectUnit("C", dim(0, 0, 1, 1));
  expectUnit("V", dim(1, 2, -3, -1));
  expectUnit("Ohm", dim(1, 2, -3, -2));
  expectUnit("ohm", dim(1, 2, -3, -2));
  expectUnit("F", dim(-1, -2, 4, 2));
  expectUnit("S", dim(-1, -2, 3, 2));
  expectUnit("Wb", dim(1, 2, -2, -1));
  expectUnit("H", dim(1, 2, -2, -2));
  expectUnit("sr", dim(0, 0, 0));
  // A pascal is a newton per square metre, a watt a joule per second.
  EXPECT_TRUE(parseUnit("Pa").dim.equals(parseUnit("N/m2").dim));
  EXPECT_TRUE(parseUnit("W").dim.equals(parseUnit("J/s").dim));
  EXPECT_TRUE(parseUnit("V").dim.equals(parseUnit("W/A").dim));
  EXPECT_TRUE(parseUnit("Ohm").dim.equals(parseUnit("V/A").dim));
}

TEST(UnitParse, NonSiUnits) {
  expectUnit("bar", dim(1, -1, -2, 0, 0, 1e5));
  expectUnit("l", dim(0, 3, 0, 0, 0, 1e-3));
  expectUnit("L", dim(0, 3, 0, 0, 0, 1e-3));
  expectUnit("l/min", dim(0, 3, -1, 0, 0, 1e-3 / 60));
  expectUnit("t", dim(1, 0, 0, 0, 0, 1e3));
  expectUnit("deg", dim(0, 0, 0, 0, 0, std::numbers::pi / 180));
  expectUnit("rpm", dim(0, 0, -1, 0, 0, 2 * std::numbers::pi / 60));
  // 1 dm3/(s.bar) = 1e-8 m3/(s.Pa), as the ISO 6358 sonic conductance comment says.
  EXPECT_NEAR(parseUnit("dm3/(s.bar)").dim.scale, 1e-8, 1e-20);
  EXPECT_TRUE(parseUnit("dm3/(s.bar)").dim.sameExponents(parseUnit("m3/(s.Pa)").dim));
}

TEST(UnitParse, OffsetUnitsStandAlone) {
  Unit c = parseUnit("degC");
  EXPECT_TRUE(c.hasOffset);
  EXPECT_DOUBLE_EQ(c.offset, 273.15);
  EXPECT_TRUE(c.dim.sameExponents(dim(0, 0, 0, 0, 1)));
  Unit f = parseUnit("degF");
  EXPECT_TRUE(f.hasOffset);
  // 0 degF = 255.372 K.
  EXPECT_NEAR(f.dim.scale * f.offset, 255.3722, 1e-4);
  expectSyntaxError("degC/s", "the offset unit 'degC' must stand alone");
  expectSyntaxError("degC2", "must stand alone");
  expectSyntaxError("kdegC", "unknown unit 'kdegC' (the unit 'degC' takes no prefix)");
}

TEST(UnitParse, MalformedStrings) {
  expectSyntaxError("", "empty unit string");
  expectSyntaxError("kg m", "spaces are not allowed in a unit string (at character 3)");
  expectSyntaxError("foo", "unknown unit 'foo'");
  expectSyntaxError("kg.foo", "unknown unit 'foo'");
  expectSyntaxError("kmin", "unknown unit 'kmin' (the unit 'min' takes no prefix)");
  expectSyntaxError("m.", "expected a unit at the end of the unit string");
  expectSyntaxError(".m", "unexpected '.' at character 1");
  expectSyntaxError("m/", "expected a unit at the end");
  expectSyntaxError("m/s/s", "a second '/' needs parentheses (at character 4): write a/(b.c)");
  expectSyntaxError("J/kg.K", "'.' after a denominator is ambiguous (at character 5)");
  expectSyntaxError("(m.s", "missing ')' for the '(' at character 1");
  expectSyntaxError("m)", "unexpected ')' at character 2");
  expectSyntaxError(
      "2m", "unexpected '2' at character 1 (an exponent follows its unit, as in m2 or s-1)");
  expectSyntaxError("m-", "expected digits after the sign of an exponent");
  expectSyntaxError("m^2", "unknown unit 'm^'");
  expectSyntaxError("m12345", "exponent too large");
  expectSyntaxError("()", "unexpected ')' at character 2");
}

TEST(Dimension, Algebra) {
  Dimension pa = parseUnit("Pa").dim, m2 = parseUnit("m2").dim, n = parseUnit("N").dim;
  EXPECT_TRUE((pa * m2).equals(n));
  EXPECT_TRUE((n / m2).equals(pa));
  EXPECT_TRUE(m2.pow(Rational(1, 2)).equals(parseUnit("m").dim));
  EXPECT_TRUE(parseUnit("bar").dim.pow(Rational(2)).sameExponents(pa.pow(Rational(2))));
  EXPECT_NEAR(parseUnit("bar").dim.pow(Rational(2)).scale, 1e10, 1);
  EXPECT_FALSE(parseUnit("bar").dim.equals(pa));
  EXPECT_TRUE(parseUnit("bar").dim.sameExponents(pa));
  EXPECT_TRUE((pa / pa).isDimensionless());
  Dimension half = parseUnit("Pa").dim.pow(Rational(1, 2));
  EXPECT_EQ(half.exponent[kKilogram], Rational(1, 2));
  EXPECT_EQ(half.exponent[kMetre], Rational(-1, 2));
  EXPECT_EQ(half.exponent[kSecond], Rational(-1));
}

TEST(Dimension, ReadableForms) {
  EXPECT_EQ(baseForm(parseUnit("Pa").dim), "kg.m-1.s-2");
  EXPECT_EQ(describe(parseUnit("Pa").dim), "Pa (kg.m-1.s-2)");
  EXPECT_EQ(describe(parseUnit("Pa/s").dim), "Pa.s-1 (kg.m-1.s-3)");
  EXPECT_EQ(describe(parseUnit("Pa.s").dim), "Pa.s (kg.m-1.s-1)");
  EXPECT_EQ(describe(parseUnit("kg/s").dim), "kg.s-1");
  EXPECT_EQ(describe(parseUnit("m").dim), "m");
  EXPECT_EQ(describe(parseUnit("m3").dim), "m3");
  EXPECT_EQ(describe(parseUnit("1").dim), "1");
  EXPECT_EQ(describe(parseUnit("N.m").dim), "J (kg.m2.s-2)");
  EXPECT_EQ(describe(parseUnit("bar").dim), "bar (1e5 kg.m-1.s-2)");
  EXPECT_EQ(describe(parseUnit("kPa").dim), "kPa (1e3 kg.m-1.s-2)");
  EXPECT_EQ(describe(parseUnit("mm").dim), "mm (1e-3 m)");
  EXPECT_EQ(describe(parseUnit("min").dim), "min (60 s)");
  EXPECT_EQ(describe(parseUnit("deg").dim), "deg (0.0174533)");
  EXPECT_EQ(describe(parseUnit("m3/(s.Pa)").dim), "kg-1.m4.s");
  EXPECT_EQ(describe(parseUnit("J/(kg.K)").dim), "m2.s-2.K-1");
  EXPECT_EQ(describe(parseUnit("Pa").dim.pow(Rational(1, 2))), "kg^(1/2).m^(-1/2).s-1");
}

}  // namespace
}  // namespace pneumo::units
