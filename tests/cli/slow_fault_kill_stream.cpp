// A worker killed while its stage streams rows: the row file it leaves has no trailer and no result file
// names it; the attempt is recorded as failed (crash), the retry streams the rows again, and the store holds
// exactly one complete copy of them.
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>

#include "cli_util.hpp"
#include "view_tables.hpp"

namespace dpiflow::testing {
namespace {
namespace fs = std::filesystem;

const char* kWf = R"(campaign: kill
store: kill.sqlite
tasks:
  rows:
    stage: rows
    params: {rows: 4000000, seed: 3}
    retries: 1
)";

// A row file in the spool that has data but whose stage is still writing it (no result file yet).
bool streaming(const std::string& spool) {
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(spool, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (it->path().extension() != ".rows" || fs::file_size(it->path(), ec) == 0) continue;
    const auto attempt_dir = it->path().parent_path().parent_path();  // K.A.d
    const std::string base = attempt_dir.string().substr(0, attempt_dir.string().size() - 2);
    if (!fs::exists(base + ".result.json")) return true;
  }
  return false;
}

std::vector<pid_t> children(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/task/" + std::to_string(pid) + "/children");
  std::vector<pid_t> out;
  for (pid_t c; in >> c;) out.push_back(c);
  return out;
}

TEST(FaultKillStream, WorkerKilledMidStreamIsRetriedAndNothingPartialIsStored) {
  ScratchDir d;
  auto wf = d.file("wf.yaml", kWf);
  Background bg({"run", wf, "-j", "1"}, d.path, d.path);
  const std::string spool = d.path + "/kill.sqlite.spool";
  bool seen = false;
  for (int i = 0; i < 20000 && !seen && bg.running(); ++i) {
    seen = streaming(spool);
    if (!seen) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_TRUE(seen) << "no row file appeared: " << slurp_file(bg.err);
  const auto kids = children(bg.pid);
  ASSERT_EQ(kids.size(), 1u) << "expected one worker";
  ASSERT_EQ(::kill(kids[0], SIGKILL), 0);
  ASSERT_EQ(bg.wait(300), 0) << slurp_file(bg.out) << slurp_file(bg.err);
  const std::string store = d.path + "/kill.sqlite";
  EXPECT_EQ(sql_cell(store, "SELECT count(*) FROM attempt"), "2");
  EXPECT_EQ(
      sql_cell(store, "SELECT count(*) FROM attempt WHERE status = 'failed' AND error LIKE '%signal 9%'"),
      "1");
  EXPECT_EQ(sql_cell(store, "SELECT count(*) || '-' || min(row) || '-' || max(row) FROM rows_row"),
            "4000000-0-3999999");
  EXPECT_EQ(sql_cell(store, "SELECT count(*) FROM result"), "1");
}

}  // namespace
}  // namespace dpiflow::testing
