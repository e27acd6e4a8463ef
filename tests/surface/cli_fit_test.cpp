// `dpiflow fit` end to end: coefficients from a CSV, JSON output, and the errors users see.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/core/json.hpp"

namespace fs = std::filesystem;

namespace {

struct Run {
  int rc;
  std::string out, err;
};

Run run(const std::string& args) {
  fs::path dir = fs::temp_directory_path() / ("dpiflow_fit_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::string cmd =
      std::string(DPIFLOW_BIN) + " " + args + " >" + (dir / "out").string() + " 2>" + (dir / "err").string();
  int status = std::system(cmd.c_str());
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  return {WEXITSTATUS(status), slurp(dir / "out"), slurp(dir / "err")};
}

std::string write_csv(const std::string& name, const std::string& text) {
  fs::path p = fs::temp_directory_path() / ("dpiflow_fit_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p) << text;
  return p.string();
}

std::string grid_csv() {
  std::ostringstream os;
  os << "velocity,angle,fpf,w\n";
  for (int v = 5; v <= 20; v += 5)
    for (int t = 15; t <= 90; t += 15)
      os << v << "," << t << "," << 0.5 + 0.25 * v - 0.125 * t + 0.0625 * v * t << ",1\n";
  return os.str();
}

class CliFit : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(DPIFLOW_BIN)) GTEST_SKIP() << "dpiflow binary not built: " << DPIFLOW_BIN;
  }
};

}  // namespace

TEST_F(CliFit, JsonCoefficientsOfAnExactModel) {
  auto csv = write_csv("exact.csv", grid_csv());
  auto r = run("fit " + csv +
               " --model \"a + b*velocity + c*angle + d*velocity*angle\" --response fpf --format json");
  ASSERT_EQ(r.rc, 0) << r.err;
  auto j = dpiflow::Json::parse(r.out);
  EXPECT_NEAR(j["coefficients"]["a"].get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(j["coefficients"]["b"].get<double>(), 0.25, 1e-13);
  EXPECT_NEAR(j["coefficients"]["c"].get<double>(), -0.125, 1e-13);
  EXPECT_NEAR(j["coefficients"]["d"].get<double>(), 0.0625, 1e-14);
  EXPECT_EQ(j["n"], 24);
  EXPECT_EQ(j["solver"], "qr");
  EXPECT_EQ(j["residuals"].size(), 24u);
}

TEST_F(CliFit, TablePrintsCoefficientsAndDiagnostics) {
  auto csv = write_csv("table.csv", grid_csv());
  auto r = run("fit " + csv + " --model \"a + b*velocity + c*angle^2\" -y fpf --loss huber:0.5 --cv kfold:4");
  ASSERT_EQ(r.rc, 0) << r.err;
  for (const char* s :
       {"coefficient", "std_error", "R^2", "CV RMSE (kfold4)", "condition number", "Ceres Solver Report"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
}

TEST_F(CliFit, CsvErrorsNameFileAndLine) {
  auto csv = write_csv("ragged.csv", "v,y\n1,2\n# comment\n3\n");
  auto r = run("fit " + csv + " --model \"a + b*v\" -y y");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find(csv + ":4: 1 fields, the header has 2"), std::string::npos) << r.err;

  csv = write_csv("nan.csv", "v,y\n1,2\n2,abc\n3,4\n");
  r = run("fit " + csv + " --model \"a + b*v\" -y y");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find(csv + ":3: column 'y' (field 2) holds 'abc', not a finite number"), std::string::npos)
      << r.err;
  csv = write_csv("nanvar.csv", "v,y\n1,2\nnan,3\n3,4\n");  // strtod reads "nan": still not a number
  r = run("fit " + csv + " --model \"a + b*v\" -y y");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find(csv + ":3: column 'v' (field 1) holds 'nan'"), std::string::npos) << r.err;
}

TEST_F(CliFit, ModelNamesThatAreNotColumnsAreRefused) {
  auto csv = write_csv("novar.csv", grid_csv());
  auto r = run("fit " + csv + " --model \"a + b*speed\" -y fpf");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("--model uses no column of the CSV as a variable ('a', 'b', 'speed' are all "
                       "coefficients); columns: "),
            std::string::npos)
      << r.err;
  r = run("fit " + csv + " --model \"a + b*velocity + c*temp\" -y fpf");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("'temp' is not a column of the CSV, so 'c*temp' is a product of two coefficients"),
            std::string::npos)
      << r.err;
}

TEST_F(CliFit, UnknownFunctionIsNamedWithTheKnownOnes) {
  auto csv = write_csv("fn.csv", grid_csv());
  auto r = run("fit " + csv + " --model \"a + b*foo(velocity)\" -y fpf");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(
      r.err.find("column 7: unknown function 'foo' (known functions: exp, inv_logit, log, logistic, sqrt)"),
      std::string::npos)
      << r.err;
}

TEST_F(CliFit, UnknownColumnSuggestsTheNearest) {
  auto csv = write_csv("cols.csv", grid_csv());
  auto r = run("fit " + csv + " --model \"a + b*velocity\" -y fpff");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("'fpff' is not a column of the CSV (did you mean 'fpf'?)"), std::string::npos)
      << r.err;
  r = run("fit " + csv + " --model \"a + b*velocty\" -y fpf");
  EXPECT_NE(r.err.find("'velocty' is taken as a coefficient (did you mean the column 'velocity'?)"),
            std::string::npos)
      << r.err;
}

TEST_F(CliFit, BadExpressionShowsThePosition) {
  auto csv = write_csv("expr.csv", grid_csv());
  auto r = run("fit " + csv + " --model \"a + b*(velocity\" -y fpf");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("--model: column 16: missing ')'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("\n  " + std::string(15, ' ') + "^\n"), std::string::npos)
      << r.err;  // caret under column 16
}

TEST_F(CliFit, RankDeficientModelIsAnInputError) {
  auto csv = write_csv("rank.csv", "v,t,y\n1,5,1\n2,5,2\n3,5,3\n4,5,4\n");
  auto r = run("fit " + csv + " --model \"a + b*v + c*t\" -y y");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("Variable t never varies"), std::string::npos) << r.err;
}
