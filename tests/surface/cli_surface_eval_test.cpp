// `dpiflow surface eval` end to end: a tiny impact grid (20 um carrier, 16 drugs, 3 x 3 points) is run and
// fitted through the engine; eval must equal the stored coefficients put through the documented consistency
// step (docs/surfaces.md: clamp each fraction to [0, 1], divide by their sum, fpf_loaded <= aerosol), flag
// points outside the domain, and refuse bad input with exit code 2.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "engine/core/json.hpp"
#include "tests/cli/cli_util.hpp"

namespace fs = std::filesystem;
using dpiflow::Json;

namespace {

using dpiflow::testing::CliResult;
using dpiflow::testing::dpiflow_line;
using dpiflow::testing::scratch_dir;
using dpiflow::testing::slurp_file;

class SurfaceEvalCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::remove_all(scratch_dir());
    fs::create_directories(scratch_dir());
    std::ofstream(scratch_dir() / "wf.yaml") << R"(campaign: evaltest
store: s.sqlite
tasks:
  impact:
    stage: impact
    params: {carrier: {diameter: 20 um}, drug: {diameter: 2 um}, stiffness: reduced, end_window: 10 us,
             max_time: 200 us}
    sweep: {velocity: [1 m/s, 2 m/s, 4 m/s], angle: [30 deg, 60 deg, 90 deg], orientation: [0]}
  surface:
    stage: surface
    needs: impact
    group_by: carrier.diameter
)";
    const CliResult r = dpiflow_line("run wf.yaml -q -j 2");
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    const CliResult q = dpiflow_line("query surface --store s.sqlite --format json");
    ASSERT_EQ(q.code, 0) << q.err;
    const Json rows = Json::parse(q.out);
    ASSERT_EQ(rows.size(), 4u);
    key_ = rows[0]["key"].get<std::string>();
    const CliResult c = dpiflow_line("query surface_coef --store s.sqlite --format json");
    ASSERT_EQ(c.code, 0) << c.err;
    for (const auto& row : Json::parse(c.out))
      coef_[row["response"].get<std::string>()][row["name"].get<std::string>()] = row["value"].get<double>();
  }
  // the paper's Eq. 5 from the stored coefficients, clamped to [0, 1]
  static double poly(const std::string& resp, double v, double th) {
    auto& c = coef_.at(resp);
    const double x = c.at("a") + c.at("b") * v + c.at("c") * th + c.at("d") * v * v + c.at("e") * th * th;
    return std::clamp(x, 0.0, 1.0);
  }
  static std::string key_;
  static std::map<std::string, std::map<std::string, double>> coef_;
};
std::string SurfaceEvalCli::key_;
std::map<std::string, std::map<std::string, double>> SurfaceEvalCli::coef_;

TEST_F(SurfaceEvalCli, EqualsStoredCoefficientsAfterTheConsistencyStep) {
  ASSERT_FALSE(key_.empty());
  const CliResult r = dpiflow_line("surface eval --store s.sqlite " + key_.substr(0, 12) +
                                   " --at v=1.5,theta=45 --at v=3.5,theta=80 --format json");
  ASSERT_EQ(r.code, 0) << r.err;
  const Json doc = Json::parse(r.out);
  EXPECT_EQ(doc["key"], key_);
  EXPECT_NEAR(doc["carrier_diameter"].get<double>(), 20e-6, 1e-12);
  ASSERT_EQ(doc["points"].size(), 2u);
  for (const auto& p : doc["points"]) {
    const double v = p["velocity_m_s"], th = p["angle_deg"];
    double af = poly("aerosol_fraction", v, th), rp = poly("rpf_loaded", v, th),
           dp = poly("dpf_loaded", v, th);
    const double sum = af + rp + dp;
    ASSERT_GT(sum, 0);
    af /= sum, rp /= sum, dp /= sum;
    const double fp = std::min(poly("fpf_loaded", v, th), af);
    EXPECT_NEAR(p["aerosol_fraction"].get<double>(), af, 1e-9) << p.dump();
    EXPECT_NEAR(p["dpf_loaded"].get<double>(), dp, 1e-9) << p.dump();
    EXPECT_NEAR(p["rpf_loaded"].get<double>(), rp, 1e-9) << p.dump();
    EXPECT_NEAR(p["fpf_loaded"].get<double>(), fp, 1e-9) << p.dump();
    EXPECT_FALSE(p["outside_domain"].get<bool>());
  }
}

TEST_F(SurfaceEvalCli, OutsideTheDomainIsFlaggedAndClamped) {
  const CliResult r =
      dpiflow_line("surface eval --store s.sqlite " + key_ + " --at v=9,theta=45 --at v=4,theta=45");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("outside domain (clamped)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 of 2 points outside the fitted domain"), std::string::npos) << r.out;
  // clamped to the edge: the same fractions as at v = 4
  const CliResult j = dpiflow_line("surface eval --store s.sqlite " + key_ +
                                   " --at v=9,theta=45 --at v=4,theta=45 --format json");
  const Json pts = Json::parse(j.out)["points"];
  EXPECT_TRUE(pts[0]["outside_domain"].get<bool>());
  EXPECT_DOUBLE_EQ(pts[0]["fpf_loaded"].get<double>(), pts[1]["fpf_loaded"].get<double>());
}

TEST_F(SurfaceEvalCli, BadInputIsRefusedWithExitCode2) {
  CliResult r = dpiflow_line("surface eval --store s.sqlite " + key_ + " --at v=2");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--at"), std::string::npos) << r.err;
  r = dpiflow_line("surface eval --store s.sqlite " + key_ + " --at v=2,phi=3");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("unknown name 'phi'"), std::string::npos) << r.err;
  // an impact task is not a surface task
  const CliResult q = dpiflow_line("query impact --store s.sqlite --format json --columns key");
  const std::string impact_key = Json::parse(q.out)[0]["key"].get<std::string>();
  r = dpiflow_line("surface eval --store s.sqlite " + impact_key + " --at v=2,theta=45");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("not a surface task"), std::string::npos) << r.err;
}

}  // namespace
