// Fault injection (as SQLite tests itself): SIGKILL the coordinator at 20 or more random moments of a real
// multi-task campaign (worker-pool and inline tasks, point to point and fan-in), resume each time, and check
// that the final results equal those of an uninterrupted run, that no task whose result was committed ran
// twice (exactly one ok attempt per key), that nothing is left `running`, and that PRAGMA integrity_check is
// ok.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <map>
#include <random>

#include "../cli/cli_util.hpp"

namespace dpiflow::testing {
namespace {

const char* kCampaign = R"(campaign: fault
store: fault.sqlite
tasks:
  a:
    stage: noop
    sweep: {x: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20], sleep: [5 ms, 15 ms, 25 ms]}
  b:
    stage: noop
    needs: a
    group_by: sleep
    params: {x: 1000}
  c:
    stage: noop
    needs: a
  d:
    stage: noop
    needs: b
    executor: inline
    params: {x: 0.5}
)";

struct Db {
  sqlite3* db = nullptr;
  explicit Db(const std::string& path) {
    if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK)
      throw std::runtime_error("cannot open " + path);
  }
  ~Db() { sqlite3_close(db); }
  std::vector<std::vector<std::string>> rows(const std::string& sql) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) != SQLITE_OK)
      throw std::runtime_error(std::string("bad sql: ") + sqlite3_errmsg(db));
    std::vector<std::vector<std::string>> out;
    while (sqlite3_step(st) == SQLITE_ROW) {
      std::vector<std::string> r;
      for (int i = 0; i < sqlite3_column_count(st); ++i) {
        auto* t = sqlite3_column_text(st, i);
        r.push_back(t ? reinterpret_cast<const char*>(t) : "NULL");
      }
      out.push_back(std::move(r));
    }
    sqlite3_finalize(st);
    return out;
  }
  std::map<std::string, std::string> results() {
    std::map<std::string, std::string> m;
    for (auto& r : rows("SELECT key, result FROM result")) m[r[0]] = r[1];
    return m;
  }
};

TEST(FaultKillResume, TwentyRandomKillsThenResumeEqualsAnUninterruptedRun) {
  ScratchDir ref, fault;
  auto ref_wf = ref.file("wf.yaml", kCampaign);
  auto t0 = std::chrono::steady_clock::now();
  auto r = dpiflow({"run", ref_wf, "-j", "2", "-q"});
  const double T = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.code, 0) << r.out << r.err;

  const unsigned seed = std::random_device{}();
  std::mt19937 rng(seed);
  SCOPED_TRACE("seed " + std::to_string(seed) + ", uninterrupted run " + std::to_string(T) + " s");
  // Kills spread over the run: most runs make some progress before they die, and some die at start-up.
  std::uniform_real_distribution<double> delay(0.005, std::max(0.05, T / 6));
  auto wf = fault.file("wf.yaml", kCampaign);
  int kills = 0, runs = 0, final_code = -1;
  for (; runs < 400; ++runs) {
    Background bg({"run", wf, "-j", "2", "-q"}, "", fault.path);
    std::this_thread::sleep_for(std::chrono::duration<double>(delay(rng)));
    if (bg.running() && kills < 20 + 10) {
      ::kill(bg.pid, SIGKILL);
      bg.wait(10);
      ++kills;
      continue;
    }
    final_code = bg.running() ? bg.wait(120) : bg.exit_status;
    if (final_code == 0 && kills >= 20) break;
    ASSERT_EQ(final_code, 0) << slurp_file(bg.err);
    // It finished before 20 kills: start the campaign over in a fresh store, and kill sooner.
    std::filesystem::remove_all(fault.path + "/fault.sqlite");
    for (const char* ext : {"-wal", "-shm", ".lock"})
      std::filesystem::remove(fault.path + "/fault.sqlite" + ext);
    std::filesystem::remove_all(fault.path + "/fault.sqlite.spool");
    std::filesystem::remove_all(fault.path + "/fault.sqlite.artefacts");
    kills = 0;
    delay = std::uniform_real_distribution<double>(0.005, std::max(0.03, delay.b() / 2));
  }
  ASSERT_EQ(final_code, 0);
  ASSERT_GE(kills, 20);

  Db a(ref.path + "/fault.sqlite"), b(fault.path + "/fault.sqlite");
  auto ra = a.results(), rb = b.results();
  EXPECT_EQ(ra.size(), 20u * 3 + 3 + 20 * 3 + 3);
  EXPECT_EQ(ra, rb) << "results after " << kills << " kills differ from the uninterrupted run";
  auto twice =
      b.rows("SELECT key, count(*) FROM attempt WHERE status = 'ok' GROUP BY key HAVING count(*) <> 1");
  EXPECT_TRUE(twice.empty()) << twice.size() << " keys have more than one ok attempt, e.g. " << twice[0][0];
  auto without =
      b.rows("SELECT key FROM result WHERE key NOT IN (SELECT key FROM attempt WHERE status = 'ok')");
  EXPECT_TRUE(without.empty());
  EXPECT_TRUE(b.rows("SELECT id FROM attempt WHERE status = 'running'").empty());
  EXPECT_EQ(b.rows("PRAGMA integrity_check")[0][0], "ok");
  auto lost = b.rows("SELECT count(*) FROM attempt WHERE status = 'lost'");
  std::cout << "kills " << kills << ", runs " << runs + 1 << ", lost attempts " << lost[0][0] << ", seed "
            << seed << "\n";
  // The spool is reconciled and emptied by the final run.
  EXPECT_TRUE(std::filesystem::is_empty(fault.path + "/fault.sqlite.spool"));
}

}  // namespace
}  // namespace dpiflow::testing
