// `dpiflow stages NAME` shows defaults and ranges in each parameter's display unit, without truncation.
#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "cli_util.hpp"

namespace dpiflow::testing {
namespace {

// The line of `out` that lists parameter `path` ("  carrier.diameter : ..."), or "" if there is none.
std::string param_line(const std::string& out, const std::string& path) {
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("  " + path + " : ", 0) == 0) return line;
  return "";
}

TEST(CliStages, ImpactShowsDisplayUnits) {
  const auto r = dpiflow({"stages", "impact"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(param_line(r.out, "carrier.diameter"),
            "  carrier.diameter : number [um] = 100 um, range 10 .. 2000 um");
  EXPECT_EQ(param_line(r.out, "drug.diameter"), "  drug.diameter : number [um] = 2 um, range 0.1 .. 50 um");
  EXPECT_EQ(param_line(r.out, "carrier.hamaker"),
            "  carrier.hamaker : number [J] = 1.59e-19 J, range 0 .. 1e-17 J");
  EXPECT_EQ(param_line(r.out, "carrier.youngs_modulus"),
            "  carrier.youngs_modulus : number [Pa] = 3.45e+09 Pa, range 100000 .. 1e+12 Pa");
  EXPECT_EQ(param_line(r.out, "angle"), "  angle : number [deg] = 45 deg, range 1 .. 90 deg");
  EXPECT_EQ(param_line(r.out, "coating.seed"), "  coating.seed : integer = 1, range 0 .. 2147483647");
  EXPECT_EQ(r.out.find("0.000000"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("(SI)"), std::string::npos) << r.out;
}

TEST(CliStages, InhalerShowsFlowRateInLitresPerMinute) {
  const auto r = dpiflow({"stages", "inhaler"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(param_line(r.out, "flow_rate"), "  flow_rate : number [L/min] = 0 L/min, range 0 .. 1200 L/min");
  EXPECT_EQ(param_line(r.out, "geometry.chamber_radius"),
            "  geometry.chamber_radius : number [mm] = 9 mm, range 0.01 .. 200 mm");
  EXPECT_EQ(r.out.find("0.000000"), std::string::npos) << r.out;
}

TEST(CliStages, RequiredAndOneSidedRanges) {
  const auto r = dpiflow({"stages", "dem"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(param_line(r.out, "duration"), "  duration : number [us] (required), range 0 .. 1e+07 us");
  EXPECT_EQ(param_line(r.out, "dt"), "  dt : number [ns] = 0 ns, range >= 0 ns");
  EXPECT_EQ(param_line(r.out, "gravity"), "  gravity : number list [m/s^2] = [0, 0, -9.81] m/s^2");
}

}  // namespace
}  // namespace dpiflow::testing
