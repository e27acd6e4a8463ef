// The report of the real quickstart campaign (workflows/quickstart.yaml, README command 1), run end to end
// through the `dpiflow` binary in a scratch store: every CSV table of the report holds exactly the rows that
// `dpiflow export` gives for the campaign, and the summary and the HTML page carry its FPF table and plots.
// Slow (the whole pipeline: 20-80 s on 2 cores, by load), so it is not in the sanitizer pass.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "../cli/cli_util.hpp"
#include "read_csv.hpp"

namespace dpiflow::testing {
namespace {

namespace fs = std::filesystem;

// Rows of a CSV as one string each, every field that reads as a finite number rewritten with 12 significant
// digits, so that two writers that print a double with different digit counts compare equal and any other
// difference shows.
std::vector<std::string> normalised_rows(const std::string& text) {
  std::vector<std::string> out;
  for (const auto& fields : read_csv(text)) {
    std::string row;
    for (const auto& f : fields) {
      char* end = nullptr;
      const double x = std::strtod(f.c_str(), &end);
      if (!f.empty() && end && *end == '\0' && std::isfinite(x)) {
        char buf[40];
        std::snprintf(buf, sizeof buf, "%.12g", x);
        row += buf;
      } else {
        row += "\"" + f + "\"";
      }
      row += '|';
    }
    out.push_back(row);
  }
  return out;
}

TEST(QuickstartReport, TablesMatchTheStoreAndThePageCarriesTheFpfTable) {
  ScratchDir d;
  std::string wf = slurp_file(std::string(DPIFLOW_SOURCE_DIR) + "/workflows/quickstart.yaml");
  const std::regex store_line("\nstore: [^\n]*\n");
  ASSERT_TRUE(std::regex_search(wf, store_line)) << "workflows/quickstart.yaml names no store";
  wf = std::regex_replace(wf, store_line, "\nstore: quickstart.sqlite\n");
  const auto wf_path = d.file("quickstart.yaml", wf);

  auto run = dpiflow({"-q", "run", wf_path, "-j", "2"});
  ASSERT_EQ(run.code, 0) << run.out << run.err;
  const auto out = d.path + "/report";
  auto rep = dpiflow({"report", "-w", wf_path, "--out", out});
  ASSERT_EQ(rep.code, 0) << rep.out << rep.err;
  EXPECT_NE(rep.out.find("FPF table, campaign quickstart"), std::string::npos) << rep.out;

  // Every table of the report against the same view exported from the store for this campaign.
  int tables = 0;
  for (const auto& e : fs::directory_iterator(out + "/tables")) {
    const auto view = e.path().stem().string();
    auto exp = dpiflow({"export", view, "-w", wf_path, "--format", "csv"});
    ASSERT_EQ(exp.code, 0) << view << ": " << exp.err;
    auto a = normalised_rows(slurp_file(e.path().string()));
    auto b = normalised_rows(exp.out);
    ASSERT_FALSE(a.empty()) << view << ": no header";
    ASSERT_FALSE(b.empty()) << view << ": no header in the export";
    EXPECT_EQ(a.front(), b.front()) << view << ": columns differ";
    std::sort(a.begin() + 1, a.end());
    std::sort(b.begin() + 1, b.end());
    EXPECT_EQ(a.size(), b.size()) << view;
    EXPECT_TRUE(a == b) << view << ": the report's rows differ from the store's";
    ++tables;
  }
  EXPECT_GE(tables, 8) << "the report should hold a table per view of the campaign's stages";

  // The dispersion rows: two flow rates of one carrier size, fractions in [0, 1], more at the higher flow.
  auto disp =
      dpiflow({"query", "dispersion", "-w", wf_path, "--columns", "flow_rate_l_min,fpf_loaded,fpf_emitted",
               "--order", "flow_rate_l_min", "--format", "csv"});
  ASSERT_EQ(disp.code, 0) << disp.err;
  auto rows = normalised_rows(disp.out);
  ASSERT_EQ(rows.size(), 3u) << disp.out;
  double fpf[2] = {0, 0};
  for (int i = 0; i < 2; ++i) {
    std::istringstream in(rows[i + 1]);
    std::string q, f, e;
    std::getline(in, q, '|');
    std::getline(in, f, '|');
    std::getline(in, e, '|');
    fpf[i] = std::stod(f);
    EXPECT_GE(fpf[i], 0.0);
    EXPECT_LE(std::stod(e), 1.0);
    EXPECT_GE(std::stod(e), fpf[i]) << "FPF_emitted is over a smaller base than FPF_loaded";
  }
  EXPECT_GT(fpf[1], fpf[0]) << "the paper's trend: more fine drug at the higher flow rate";

  const auto md = slurp_file(out + "/summary.md");
  const auto html = slurp_file(out + "/report.html");
  EXPECT_NE(md.find("quickstart"), std::string::npos);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", fpf[0]);  // the summary prints 4 significant digits
  EXPECT_NE(md.find(buf), std::string::npos) << "summary.md should carry FPF_loaded " << buf << "\n" << md;
  if (std::system("gnuplot --version > /dev/null 2>&1") == 0)
    EXPECT_NE(html.find("<svg"), std::string::npos) << "report.html should embed its plots";
  else
    std::cout << "gnuplot not installed: the plots are not checked\n";
  EXPECT_EQ(html.find("src=\"http"), std::string::npos) << "report.html must be self-contained";
}

}  // namespace
}  // namespace dpiflow::testing
