// Units: conversions, compound units, prefixes, dimension checks, unknown units, canonical doubles.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/core/units.hpp"

using namespace dpiflow;

namespace {
double q(const std::string& text, const std::string& unit) {
  std::string err;
  auto v = parse_quantity(text, unit, &err);
  EXPECT_TRUE(v.has_value()) << text << " as " << unit << ": " << err;
  return v.value_or(NAN);
}
std::string err_of(const std::string& text, const std::string& unit) {
  std::string err;
  auto v = parse_quantity(text, unit, &err);
  EXPECT_FALSE(v.has_value()) << text << " as " << unit << " gave " << v.value_or(0);
  return err;
}
}  // namespace

TEST(Units, LengthsWithPrefixes) {
  EXPECT_DOUBLE_EQ(q("100 um", "m"), 1e-4);
  EXPECT_DOUBLE_EQ(q("100um", "m"), 1e-4);
  EXPECT_DOUBLE_EQ(q("100 µm", "m"), 1e-4);  // U+00B5 micro sign
  EXPECT_DOUBLE_EQ(q("100 μm", "m"), 1e-4);  // U+03BC greek mu
  EXPECT_DOUBLE_EQ(q("2.5 mm", "m"), 2.5e-3);
  EXPECT_DOUBLE_EQ(q("3 cm", "m"), 0.03);
  EXPECT_DOUBLE_EQ(q("1.5 km", "m"), 1500);
  EXPECT_DOUBLE_EQ(q("7 nm", "m"), 7e-9);
  EXPECT_DOUBLE_EQ(q("0.001", "m"), 0.001);  // bare numbers are SI
  EXPECT_DOUBLE_EQ(q("-4e-3 m", "m"), -4e-3);
}

TEST(Units, CompoundUnits) {
  EXPECT_DOUBLE_EQ(q("15 m/s", "m/s"), 15);
  EXPECT_NEAR(q("36 km/h", "m/s"), 10, 1e-12);
  EXPECT_DOUBLE_EQ(q("1.59 g/cm^3", "kg/m^3"), 1590);
  EXPECT_DOUBLE_EQ(q("1590 kg/m^3", "kg/m^3"), 1590);
  EXPECT_NEAR(q("60 L/min", "m^3/s"), 1e-3, 1e-15);
  EXPECT_NEAR(q("2 mL/s", "m^3/s"), 2e-6, 1e-18);
  EXPECT_NEAR(q("1 L", "m^3"), 1e-3, 1e-18);
  EXPECT_DOUBLE_EQ(q("1.8e-5 Pa*s", "Pa*s"), 1.8e-5);
  EXPECT_DOUBLE_EQ(q("1.8e-5 Pa s", "Pa*s"), 1.8e-5);
  EXPECT_DOUBLE_EQ(q("1.8e-5 kg/(m*s)", "Pa*s"), 1.8e-5);
  EXPECT_DOUBLE_EQ(q("50 mJ/m^2", "J/m^2"), 0.05);
  EXPECT_DOUBLE_EQ(q("50 mJ/m^2", "N/m"), 0.05);  // same dimension
  EXPECT_DOUBLE_EQ(q("100 1/s", "1/s"), 100);
  EXPECT_DOUBLE_EQ(q("100 Hz", "1/s"), 100);
  EXPECT_DOUBLE_EQ(q("2 kPa", "Pa"), 2000);
  EXPECT_DOUBLE_EQ(q("3 MPa", "Pa"), 3e6);
  EXPECT_DOUBLE_EQ(q("8.3 GPa", "Pa"), 8.3e9);
  EXPECT_DOUBLE_EQ(q("5 N", "kg*m/s^2"), 5);
  EXPECT_DOUBLE_EQ(q("1.2e-19 J", "J"), 1.2e-19);
  EXPECT_NEAR(q("1 eV", "J"), 1.602176634e-19, 1e-30);
  EXPECT_DOUBLE_EQ(q("3 mg", "kg"), 3e-6);
  EXPECT_DOUBLE_EQ(q("3 g", "kg"), 3e-3);
}

TEST(Units, TimesAndDurations) {
  EXPECT_DOUBLE_EQ(q("2 min", "s"), 120);
  EXPECT_DOUBLE_EQ(q("1.5 h", "s"), 5400);
  EXPECT_DOUBLE_EQ(q("3 ms", "s"), 3e-3);
  EXPECT_DOUBLE_EQ(q("3 us", "s"), 3e-6);
  EXPECT_DOUBLE_EQ(q("3 ns", "s"), 3e-9);
}

TEST(Units, AnglesAreTheirOwnDimension) {
  EXPECT_NEAR(q("45 deg", "rad"), std::numbers::pi / 4, 1e-15);
  EXPECT_NEAR(q("90°", "rad"), std::numbers::pi / 2, 1e-15);
  EXPECT_DOUBLE_EQ(q("0.5 rad", "rad"), 0.5);
  EXPECT_NEAR(q("60 rpm", "rad/s"), 2 * std::numbers::pi, 1e-12);
  // an angle is not dimensionless, and a frequency is not an angular velocity
  EXPECT_NE(err_of("45 deg", "").find("angle"), std::string::npos);
  EXPECT_NE(err_of("45 deg", "m").find("is an angle, expected a length (m)"), std::string::npos);
  EXPECT_NE(err_of("10 Hz", "rad/s").find("frequency"), std::string::npos);
  EXPECT_NE(err_of("3000 rpm", "1/s").find("angular velocity"), std::string::npos);
}

TEST(Units, DimensionMismatchNamesBoth) {
  EXPECT_EQ(err_of("15 m/s", "m"), "unit 'm/s' is a velocity, expected a length (m)");
  EXPECT_NE(err_of("1 J", "Pa").find("is an energy, expected a pressure (Pa)"), std::string::npos);
  EXPECT_NE(err_of("5 kg", "kg/m^3").find("expected a density"), std::string::npos);
}

TEST(Units, UnknownUnitsAreErrorsWithHints) {
  EXPECT_EQ(err_of("100 umm", "m"), "unknown unit 'umm' (did you mean 'um'?)");
  EXPECT_NE(err_of("15 m/ss", "m/s").find("unknown unit 'ss'"), std::string::npos);
  EXPECT_NE(err_of("3 Kg", "kg").find("did you mean 'kg'?"), std::string::npos);
  EXPECT_NE(err_of("3 furlongs", "m").find("unknown unit 'furlongs'"), std::string::npos);
  EXPECT_NE(err_of("m/s", "m/s").find("not a number"), std::string::npos);
  EXPECT_NE(err_of("", "m").find("empty"), std::string::npos);
  EXPECT_NE(err_of("1e999 m", "m").find("out of range"), std::string::npos);
  EXPECT_NE(err_of("nan m", "m").find("not a finite number"), std::string::npos);
  EXPECT_NE(err_of("3 m^", "m^3").find("integer power"), std::string::npos);
}

TEST(Units, UnitFactor) {
  EXPECT_DOUBLE_EQ(unit_factor("um", "m").value(), 1e-6);
  EXPECT_NEAR(unit_factor("L/min", "m^3/s").value(), 1e-3 / 60, 1e-20);
  EXPECT_NEAR(unit_factor("deg", "rad").value(), std::numbers::pi / 180, 1e-18);
  EXPECT_FALSE(unit_factor("deg", "m").has_value());
  EXPECT_FALSE(unit_factor("bogus", "m").has_value());
}

TEST(Units, JsonQuantity) {
  EXPECT_DOUBLE_EQ(quantity(Json(2.5), "m"), 2.5);
  EXPECT_DOUBLE_EQ(quantity(Json("2.5 mm"), "m"), 2.5e-3);
  EXPECT_THROW(quantity(Json("2.5 s"), "m"), std::invalid_argument);
  EXPECT_THROW(quantity(Json::array(), "m"), std::invalid_argument);
}

TEST(Units, CanonicalDouble) {
  // "100 um" and 1e-4 are the same canonical double although 100 * 1e-6 != 1e-4 in binary
  std::string err;
  const double from_um = parse_quantity("100 um", "m", &err).value();
  EXPECT_EQ(canonical_double(from_um), canonical_double(1e-4));
  EXPECT_EQ(canonical_double(0.1 + 0.2), canonical_double(0.3));
  EXPECT_NE(0.1 + 0.2, 0.3);
  EXPECT_EQ(canonical_double(std::sqrt(2.0)), 1.41421356237310);
  EXPECT_EQ(canonical_double(-0.0), 0.0);
  EXPECT_FALSE(std::signbit(canonical_double(-0.0)));
  EXPECT_EQ(canonical_double(1.0 / 3.0), 0.333333333333333);
  // 15 significant digits: values differing in the 14th digit stay different
  EXPECT_NE(canonical_double(1.0000000000001), canonical_double(1.0000000000002));
  EXPECT_TRUE(std::isinf(canonical_double(INFINITY)));
  // the same in other units
  EXPECT_EQ(canonical_double(parse_quantity("45 deg", "rad", &err).value()),
            canonical_double(parse_quantity("0.785398163397448 rad", "rad", &err).value()));
  EXPECT_EQ(canonical_double(parse_quantity("36 km/h", "m/s", &err).value()), 10.0);
}

TEST(Units, FormatQuantity) {
  EXPECT_EQ(format_quantity(1e-4, "um"), "100 um");
  EXPECT_EQ(format_quantity(std::numbers::pi / 4, "deg"), "45 deg");
  EXPECT_EQ(format_quantity(80, "m/s"), "80 m/s");
  EXPECT_EQ(format_quantity(1e-3, "L/min"), "60 L/min");
  EXPECT_EQ(format_quantity(0.25, ""), "0.25");
}

TEST(Units, ToDisplay) {
  EXPECT_EQ(to_display(1e-4, "um"), 100.0);  // exactly, after rounding to 15 digits
  EXPECT_EQ(to_display(std::numbers::pi / 4, "deg"), 45.0);
  EXPECT_EQ(to_display(1e-3, "L/min"), 60.0);
  EXPECT_EQ(to_display(0.4e-9, "nm"), 0.4);
  EXPECT_EQ(to_display(3.45e9, ""), 3.45e9);
  EXPECT_EQ(to_display(2.5, "no-such-unit"), 2.5);
}

TEST(Units, FormatNumber) {
  EXPECT_EQ(format_number(100), "100");
  EXPECT_EQ(format_number(2000), "2000");
  EXPECT_EQ(format_number(0.499), "0.499");
  EXPECT_EQ(format_number(0.0001), "0.0001");
  EXPECT_EQ(format_number(1e-5), "1e-05");
  EXPECT_EQ(format_number(1.59e-19), "1.59e-19");
  EXPECT_EQ(format_number(3.45e9), "3.45e+09");
  EXPECT_EQ(format_number(1e12), "1e+12");
  EXPECT_EQ(format_number(200000), "200000");
  EXPECT_EQ(format_number(1e6), "1e+06");
  EXPECT_EQ(format_number(2147483647), "2147483647");  // more digits than 6: stays fixed, nothing lost
  EXPECT_EQ(format_number(-2.5), "-2.5");
  EXPECT_EQ(format_number(0), "0");
  EXPECT_EQ(format_number(-0.0), "0");
  EXPECT_EQ(format_number(1.0 / 3.0), "0.333333333333333");  // 15 significant digits
  EXPECT_EQ(format_number(0.1 + 0.2), "0.3");
  EXPECT_EQ(format_number(INFINITY), "inf");
}
