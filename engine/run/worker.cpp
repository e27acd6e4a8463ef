#include "engine/run/worker.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>

#include "engine/core/row_file.hpp"

namespace dpiflow::run {
namespace {

double cpu_seconds() {
  rusage self{}, kids{};
  ::getrusage(RUSAGE_SELF, &self);
  ::getrusage(RUSAGE_CHILDREN, &kids);
  auto sec = [](const timeval& t) { return double(t.tv_sec) + 1e-6 * double(t.tv_usec); };
  return sec(self.ru_utime) + sec(self.ru_stime) + sec(kids.ru_utime) + sec(kids.ru_stime);
}

// CPU seconds of the calling thread: what an inline task costs (it starts no children). One clock call
// instead of two getrusage calls per end of the measurement.
double thread_cpu_seconds() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// Linux: writing "5" to clear_refs resets VmHWM, so the peak is per attempt, not per worker lifetime.
void reset_peak_rss() {
  int fd = ::open("/proc/self/clear_refs", O_WRONLY | O_CLOEXEC);
  if (fd >= 0) {
    [[maybe_unused]] auto n = ::write(fd, "5", 1);
    ::close(fd);
  }
}

double peak_rss_mb() {
  double mb = 0;
  try {
    const std::string status = read_file("/proc/self/status");
    const auto at = status.find("\nVmHWM:");
    if (at != std::string::npos) mb = std::strtod(status.c_str() + at + 7, nullptr) / 1024.0;
  } catch (const std::exception&) {
  }
  rusage kids{};
  ::getrusage(RUSAGE_CHILDREN, &kids);  // child programs (command stage): their lifetime maximum
  return std::max(mb, double(kids.ru_maxrss) / 1024.0);
}

// The context of an attempt: rows given to ctx.rows() go to one row file per table in `rows_dir` (the
// attempt's spool directory), or stay in memory without one (the inline executor).
class AttemptContext : public StageContext {
 public:
  AttemptContext(const StageSpec& spec, std::string rows_dir) : spec_(spec), dir_(std::move(rows_dir)) {}

  RowWriter& rows(const std::string& table, const std::vector<std::string>& columns) override {
    if (std::none_of(spec_.tables.begin(), spec_.tables.end(),
                     [&](const TableSpec& t) { return t.name == table; }))
      throw StageError("stage " + spec_.name + " streams rows of table '" + table +
                       "', which it does not declare");
    if (dir_.empty()) return StageContext::rows(table, columns);
    auto it = files_.find(table);
    if (it != files_.end()) {
      if (it->second->columns() != columns)
        throw StageError("table " + table + " opened again with other columns");
      return *it->second;
    }
    std::filesystem::create_directories(dir_);
    auto w = std::make_unique<RowFileWriter>(dir_ + "/" + table + ".rows", table, columns);
    return *files_.emplace(table, std::move(w)).first->second;
  }

  // The streamed tables into the output: rows kept in memory as rows, files closed (their trailers written)
  // and referenced.
  void finish(StageOutput& out) {
    auto add = [&](const std::string& name, Rows rows) {
      if (out.tables.count(name))
        throw StageError("stage " + spec_.name + " gave table " + name +
                         " both in its output and through ctx.rows()");
      out.tables.emplace(name, std::move(rows));
    };
    for (auto& [name, rows] : take_rows()) add(name, std::move(rows));
    for (auto& [name, w] : files_) {
      w->close();
      Rows r;
      r.columns = w->columns();
      r.file = w->path();
      r.count = w->rows();
      add(name, std::move(r));
    }
    files_.clear();
  }

 private:
  const StageSpec& spec_;
  std::string dir_;
  std::map<std::string, std::unique_ptr<RowFileWriter>> files_;
};

bool write_line(int fd, const std::string& s) {
  const char* p = s.data();
  std::size_t n = s.size();
  while (n > 0) {
    ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += w;
    n -= std::size_t(w);
  }
  return true;
}

// Fault injection for the tests (docs/running.md): with DPIFLOW_FAULT_KILL_WORKER=STAGE:MARKER, the first
// worker handed a task of STAGE (the one that creates the file MARKER) kills itself with SIGKILL, as the
// kernel's OOM killer or a user would; every later task runs normally.
void inject_fault(const std::string& stage) {
  const char* spec = std::getenv("DPIFLOW_FAULT_KILL_WORKER");
  if (!spec) return;
  const std::string s = spec;
  const auto colon = s.find(':');
  if (colon == std::string::npos || s.compare(0, colon, stage) != 0) return;
  const int fd = ::open(s.c_str() + colon + 1, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) return;
  ::close(fd);
  ::kill(::getpid(), SIGKILL);
}

// The attempt's directories, if the stage left them empty (most do), go before the result is handed over:
// the coordinator's clean-up then finds nothing to walk (a tree walk of three directories cost it about 20
// system calls per task). A directory with files stays for the coordinator (artefacts are ingested; row
// files, in the .d directory's rows/, keep it too).
void remove_empty_dirs(const std::string& work_dir, const std::string& artefact_dir) {
  if (work_dir.empty() || artefact_dir.empty()) return;
  const auto parent = std::filesystem::path(work_dir).parent_path();
  if (parent != std::filesystem::path(artefact_dir).parent_path()) return;
  if (::rmdir(work_dir.c_str()) == 0 && ::rmdir(artefact_dir.c_str()) == 0) ::rmdir(parent.c_str());
}

}  // namespace

ResultFile run_stage_attempt(const StageSpec& spec, const StageInput& input, std::int64_t attempt,
                             bool measure_rss, const std::string& rows_dir) {
  ResultFile r;
  r.key = input.key;
  r.attempt = attempt;
  if (measure_rss) reset_peak_rss();
  // In a worker (measure_rss) the CPU time includes the programs a task runs; inline, the thread's own.
  const double cpu0 = measure_rss ? cpu_seconds() : thread_cpu_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  AttemptContext ctx(spec, rows_dir);
  try {
    r.output = spec.run(input, ctx);
    ctx.finish(r.output);
    r.ok = true;
    if (!r.output.result.is_object()) {
      r.ok = false;
      r.retryable = false;
      r.error = "stage " + spec.name + " returned a result that is not a JSON object";
    } else if (!output_finite(r.output)) {
      r.ok = false;
      r.retryable = false;
      r.error = "non-finite number (NaN or Inf) in the result of stage " + spec.name;
    }
  } catch (const StageError& e) {
    r.ok = false;
    r.retryable = false;
    r.error = e.what();
  } catch (const std::exception& e) {
    r.ok = false;
    r.error = e.what();
  } catch (...) {
    r.ok = false;
    r.error = "unknown exception";
  }
  if (!r.ok) r.output = StageOutput{};
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.cpu_s = (measure_rss ? cpu_seconds() : thread_cpu_seconds()) - cpu0;
  if (measure_rss) r.peak_rss_mb = peak_rss_mb();
  return r;
}

int worker_main(int in_fd, int out_fd, const StageRegistry& registry) {
  std::string buf;
  char chunk[4096];
  for (;;) {
    auto nl = buf.find('\n');
    if (nl == std::string::npos) {
      ssize_t n = ::read(in_fd, chunk, sizeof chunk);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return 0;  // the coordinator closed the pipe (or died): we are done
      buf.append(chunk, std::size_t(n));
      continue;
    }
    std::string line = buf.substr(0, nl);
    buf.erase(0, nl + 1);
    if (line.rfind("run ", 0) != 0) {
      std::fprintf(stderr, "dpiflow worker: unexpected line '%s'\n", line.c_str());
      return 2;
    }
    const std::string input_path = line.substr(4);
    Json doc;
    ResultFile r;
    std::string result_path, stderr_path, work_dir, artefact_dir;
    try {
      doc = Json::parse(read_file(input_path));
      result_path = doc.at("result_path").get<std::string>();
      stderr_path = doc.at("stderr_path").get<std::string>();
      r.key = doc.at("key").get<std::string>();
      r.attempt = doc.at("attempt").get<std::int64_t>();
      work_dir = doc.value("work_dir", "");
      artefact_dir = doc.value("artefact_dir", "");
    } catch (const std::exception& e) {
      std::fprintf(stderr, "dpiflow worker: bad input document %s: %s\n", input_path.c_str(), e.what());
      return 2;
    }
    // This attempt's stdout and stderr (and those of any program it starts) go to its own file.
    std::fflush(stdout);
    std::fflush(stderr);
    std::cout.flush();
    int efd = ::open(stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
    if (efd >= 0) {
      ::dup2(efd, 1);
      ::dup2(efd, 2);
      ::close(efd);
    }
    try {
      const StageSpec* spec = registry.find(doc.at("stage").get<std::string>());
      if (!spec)
        throw StageError("this dpiflow build has no stage '" + doc.at("stage").get<std::string>() + "'");
      inject_fault(spec->name);
      StageInput in = input_from_json(std::move(doc));
      // Streamed rows go next to the attempt's work directory: <spool>/<key>.<attempt>.d/rows.
      const std::string rows_dir = in.work_dir.empty()
                                       ? std::string()
                                       : (std::filesystem::path(in.work_dir).parent_path() / "rows").string();
      r = run_stage_attempt(*spec, in, r.attempt, true, rows_dir);
    } catch (const StageError& e) {
      r.ok = false;
      r.retryable = false;
      r.error = e.what();
    } catch (const std::exception& e) {
      r.ok = false;
      r.error = std::string("bad input document: ") + e.what();
    }
    std::fflush(stdout);
    std::fflush(stderr);
    std::cout.flush();
    std::cerr.flush();
    remove_empty_dirs(work_dir, artefact_dir);
    try {
      // Not fsynced: the file is a hand-over to the coordinator, not the record. A killed worker cannot tear
      // it (tmp + rename); a machine crash can lose it, and then the task runs again (the coordinator
      // validates every result file before it ingests it). Two fsyncs per task cost more than a noop task.
      write_file_atomic(result_path, result_to_json(std::move(r)).dump(), false);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "dpiflow worker: %s\n", e.what());
      return 3;
    }
    if (!write_line(out_fd, "done " + result_path + "\n")) return 0;
  }
}

}  // namespace dpiflow::run
