// Store throughput: register + ingest N tiny tasks in batches, then done_keys over all of them.
//   store_ingest [N=10000] [BATCH=100] [REPEATS=5] [BATCHED_BEGIN=1]
// Prints the median over REPEATS fresh stores (in a temporary directory) of each phase.
// bench/README-store.md.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/core/registry.hpp"
#include "store/store.hpp"

namespace fs = std::filesystem;
using namespace dpiflow;
using Clock = std::chrono::steady_clock;

namespace {

std::string key_of(int i) {
  char buf[65];
  std::snprintf(buf, sizeof buf, "%064x", i * 2654435761u);
  return buf;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

double secs(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 10000;
  const int batch_size = argc > 2 ? std::atoi(argv[2]) : 100;
  const int repeats = argc > 3 ? std::atoi(argv[3]) : 5;
  // 1: begin_attempts (one transaction per batch); 0: begin_attempt per task (one commit each).
  const bool batched_begin = argc > 4 ? std::atoi(argv[4]) != 0 : true;

  StageRegistry reg;
  StageSpec s;
  s.name = "tiny";
  s.version = "1";
  s.tables = {{"tiny_result", {{"value", ColumnType::Real, ""}, {"n", ColumnType::Integer, ""}}, ""}};
  s.views = {{"tiny", "tiny_result", {{"x_m", "x", 1.0}}, true, ""}};
  s.run = [](const StageInput&, StageContext&) { return StageOutput{}; };
  reg.add(s);

  std::vector<double> t_register, t_ingest, t_begin, t_done_all, t_done_none;
  for (int r = 0; r < repeats; ++r) {
    std::string tmpl = (fs::temp_directory_path() / "dpiflow-bench-XXXXXX").string();
    std::vector<char> buf(tmpl.begin(), tmpl.end());
    buf.push_back('\0');
    if (!mkdtemp(buf.data())) return 1;
    const std::string dir = buf.data();
    {
      auto store = store::Store::open(dir + "/b.sqlite", store::Store::Mode::Coordinator, &reg);
      Workflow wf;
      wf.campaign = "bench";
      std::vector<std::string> keys;
      for (int i = 0; i < n; ++i) {
        TaskSpec t;
        t.key = key_of(i);
        t.name = "tiny";
        t.stage = "tiny";
        t.version = "1";
        t.params = Json{{"x", i * 1e-3}};
        t.labels = {{"x", i * 1e-3}};
        keys.push_back(t.key);
        wf.tasks.push_back(std::move(t));
      }
      auto t0 = Clock::now();
      auto none = store->done_keys(keys);
      auto t1 = Clock::now();
      store->register_campaign(wf);
      auto t2 = Clock::now();
      double begin_s = 0;
      for (int i = 0; i < n; i += batch_size) {
        std::vector<store::FinishedTask> batch;
        std::vector<std::pair<std::string, store::AttemptInfo>> starts;
        store::AttemptInfo a;
        a.executor = "inline";
        a.host = "bench";
        a.dpiflow_version = "bench";
        a.stage_version = "1";
        for (int k = i; k < std::min(n, i + batch_size); ++k) starts.emplace_back(keys[std::size_t(k)], a);
        auto b0 = Clock::now();
        std::vector<std::int64_t> ids;
        if (batched_begin) {
          ids = store->begin_attempts(starts);
        } else {
          for (const auto& [key, info] : starts) ids.push_back(store->begin_attempt(key, info));
        }
        begin_s += secs(b0, Clock::now());
        for (int k = i; k < std::min(n, i + batch_size); ++k) {
          store::FinishedTask f;
          f.key = keys[std::size_t(k)];
          f.attempt = ids[std::size_t(k - i)];
          f.output.result = {{"value", k}};
          Rows rows;
          rows.columns = {"value", "n"};
          rows.data = Json::array({Json::array({k * 0.5, k})});
          f.output.tables["tiny_result"] = rows;
          f.info = a;
          f.info.status = store::AttemptStatus::Ok;
          f.info.wall_s = 1e-4;
          batch.push_back(std::move(f));
        }
        store->ingest(batch);
      }
      auto t3 = Clock::now();
      auto all = store->done_keys(keys);
      auto t4 = Clock::now();
      if (none.size() != 0 || all.size() != std::size_t(n)) {
        std::fprintf(stderr, "wrong done_keys counts\n");
        return 1;
      }
      t_done_none.push_back(secs(t0, t1));
      t_register.push_back(secs(t1, t2));
      t_ingest.push_back(secs(t2, t3));
      t_begin.push_back(begin_s);
      t_done_all.push_back(secs(t3, t4));
    }
    fs::remove_all(dir);
  }
  const double ing = median(t_ingest);
  std::printf("tasks %d, batch %d, repeats %d, %s (medians)\n", n, batch_size, repeats,
              batched_begin ? "begin_attempts per batch" : "begin_attempt per task");
  std::printf("register_campaign        %8.1f ms\n", 1e3 * median(t_register));
  std::printf("begin_attempt + ingest   %8.1f ms  = %.0f tasks/s\n", 1e3 * ing, n / ing);
  std::printf("  of which begin_attempt  %8.1f ms\n", 1e3 * median(t_begin));
  std::printf("done_keys (none done)    %8.2f ms\n", 1e3 * median(t_done_none));
  std::printf("done_keys (all done)     %8.2f ms\n", 1e3 * median(t_done_all));
  return 0;
}
