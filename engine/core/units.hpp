// Quantities with units: "100 um", "15 m/s", "45 deg", "60 L/min", "1.2e-19 J". A bare number is SI.
// Inside the program everything is SI; angles are radians.
#pragma once
#include <optional>
#include <string>

#include "engine/core/json.hpp"

namespace dpiflow {

// Parse `text` (a number, optionally followed by a unit) as a quantity of SI unit `si_unit` ("m", "m/s",
// "rad", "J", "Pa", "kg/m^3", "m^3/s", "1/s", "rad/s", "N", "kg", "s", "J/m^2", "Pa*s", "" for
// dimensionless). Returns the value in SI, or nullopt with *error set (unknown unit, wrong dimension, not a
// number), e.g. "unit 'm/s' is a velocity, expected a length (m)" or "unknown unit 'umm' (did you mean
// 'um'?)".
std::optional<double> parse_quantity(const std::string& text, const std::string& si_unit, std::string* error);

// Same for a JSON value: a number (taken as SI) or a string with a unit. Throws std::invalid_argument.
double quantity(const Json& value, const std::string& si_unit);

// Scale factor from `unit` to SI and its dimension check; nullopt if unknown or not of dimension `si_unit`.
std::optional<double> unit_factor(const std::string& unit, const std::string& si_unit);

// Round to 15 significant digits, so that "100 um" and 1e-4 give the same canonical double.
double canonical_double(double v);

// Format an SI value in a display unit for messages and tables: format_quantity(1e-4, "um") == "100 um".
std::string format_quantity(double si,
                            const std::string& display_unit);  // (not "si_value": a macro of <signal.h>)

// An SI value expressed in `display_unit` (si / the unit's factor), rounded to 15 significant digits so that
// to_display(1e-4, "um") == 100 exactly; the value itself when the unit is "" or unknown.
double to_display(double si, const std::string& display_unit);

// A number in %g style without truncation: up to 15 significant digits, trailing zeros trimmed, scientific
// notation from 1e+06 on (unless more digits are needed) and below 1e-4: "100", "0.499", "1590", "1.59e-19",
// "3.45e+09", "2147483647".
std::string format_number(double v);

}  // namespace dpiflow
