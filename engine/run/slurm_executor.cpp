#include "engine/run/slurm_executor.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>
#include <thread>

#include <spdlog/spdlog.h>

#include "engine/run/result_event.hpp"

namespace dpiflow::run {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::string quoted(const std::string& s) {  // for /bin/sh
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string slurm_time(double s) {  // --time as D-HH:MM:SS (minutes are Slurm's granularity: round up)
  const long m = std::max(1L, long(std::ceil(s / 60.0)));
  char buf[64];
  std::snprintf(buf, sizeof buf, "%ld-%02ld:%02ld:00", m / 1440, (m / 60) % 24, m % 60);
  return buf;
}

// The batch script of one array: element i runs, one after another, the tasks listed as "i PATH" in the
// manifest, by feeding `dpiflow worker` the lines of its protocol (docs/running.md, "Worker protocol").
std::string batch_script(const std::string& manifest, const std::string& exe,
                         const std::vector<std::string>& extra_args) {
  std::string cmd = quoted(exe);
  for (const auto& a : extra_args) cmd += " " + quoted(a);
  return "#!/bin/sh\n"
         "# written by dpiflow: element $SLURM_ARRAY_TASK_ID runs the tasks listed under its index in\n"
         "# " +
         manifest +
         "\n"
         "awk -v i=\"$SLURM_ARRAY_TASK_ID\" '$1 == i { sub(/^[0-9]+ /, \"\"); print \"run \" $0 }' " +
         quoted(manifest) + " | " + cmd + " worker --in-fd 0 --out-fd 3 3>/dev/null\n";
}

}  // namespace

SlurmExecutor::SlurmExecutor(SlurmExecutorOptions opt, SlurmClient client)
    : opt_(std::move(opt)), client_(std::move(client)) {
  std::error_code ec;
  const auto abs = fs::absolute(opt_.spool, ec);  // the elements may start in another directory
  if (!ec) opt_.spool = abs.lexically_normal().string();
}

std::size_t SlurmExecutor::free_slots() const {
  return running() >= opt_.max_in_flight ? 0 : opt_.max_in_flight - running();
}

void SlurmExecutor::submit(std::vector<Job> batch) {
  if (pending_.empty()) pending_since_ = Clock::now();
  for (auto& j : batch) pending_.push_back(std::move(j));
}

std::string SlurmExecutor::out_file(const std::string& tag, const std::string& element) const {
  const auto e = split_element_id(element);
  return (fs::path(opt_.spool) / "slurm" / (tag + "_" + (e ? e->second : "x") + ".out")).string();
}

void SlurmExecutor::send_pending() {
  if (pending_.empty()) return;
  std::vector<std::vector<Job>> groups;  // by policy, in the order the jobs came
  for (auto& j : pending_) {
    auto g = std::find_if(groups.begin(), groups.end(), [&](const auto& x) { return x[0].slurm == j.slurm; });
    if (g == groups.end()) {
      groups.emplace_back();
      g = groups.end() - 1;
    }
    g->push_back(std::move(j));
  }
  pending_.clear();
  for (auto& g : groups) send_group(g);
}

// One policy's jobs: `pack` per element, at most MaxArraySize elements per array, one sbatch per array.
void SlurmExecutor::send_group(std::vector<Job>& jobs) {
  if (array_size_ == 0)
    array_size_ = opt_.max_array_size > 0 ? opt_.max_array_size : client_.max_array_size();
  const SlurmPolicy& pol = jobs[0].slurm;
  const std::size_t pack = std::size_t(std::max(1, pol.pack));
  const int elements = pol.array_size > 0 ? std::min(pol.array_size, array_size_) : array_size_;
  const std::size_t per_array = pack * std::size_t(elements);
  const fs::path dir = fs::path(opt_.spool) / "slurm";
  std::error_code ec;
  fs::create_directories(dir, ec);
  for (std::size_t first = 0; first < jobs.size(); first += per_array) {
    const std::size_t last = std::min(jobs.size(), first + per_array);
    const std::string tag = std::to_string(jobs[first].attempt);
    const std::string manifest = (dir / (tag + ".tasks")).string();
    const std::string script = (dir / (tag + ".sh")).string();
    std::string lines;
    double time_s = 0, element_time = 0, mem_mb = pol.mem_mb;
    std::string write_error;
    std::vector<InFlight> sent;
    for (std::size_t b = first; b < last; ++b) {
      Job& job = jobs[b];
      const std::size_t element = (b - first) / pack;
      InFlight f;
      f.key = job.key;
      f.attempt = job.attempt;
      f.tag = tag;
      f.paths = spool_paths(opt_.spool, job.key, job.attempt);
      f.retry_time_factor = pol.retry_time_factor;
      f.retry_mem_factor = pol.retry_mem_factor;
      f.element = std::to_string(element);  // the array id is known after sbatch
      Json doc = input_to_json(std::move(job.input), job.name, job.labels);
      doc["attempt"] = job.attempt;
      doc["result_path"] = f.paths.result;
      doc["stderr_path"] = f.paths.stderr_file;
      try {
        write_file_atomic(f.paths.input, doc.dump(), false);
      } catch (const std::exception& e) {
        write_error = e.what();
      }
      lines += std::to_string(element) + " " + f.paths.input + "\n";
      // --time: the policy's, else the tasks' timeouts (summed over an element); retries may raise it
      const double tf = time_factor_.count(job.key) ? time_factor_[job.key] : 1.0;
      const double mf = mem_factor_.count(job.key) ? mem_factor_[job.key] : 1.0;
      if ((b - first) % pack == 0) element_time = 0;
      element_time += job.timeout_s > 0 ? job.timeout_s * tf : 0;
      time_s = std::max(time_s, pol.time_s > 0 ? pol.time_s * tf : element_time > 0 ? element_time + 60 : 0);
      mem_mb = std::max(mem_mb, pol.mem_mb * mf);
      sent.push_back(std::move(f));
    }
    const std::size_t n_elements = (last - first + pack - 1) / pack;
    try {
      write_file_atomic(manifest, lines, false);
      write_file_atomic(script, batch_script(manifest, opt_.exe, opt_.extra_args), false);
    } catch (const std::exception& e) {
      write_error = e.what();
    }
    std::vector<std::string> args;
    args.push_back("--array=0-" + std::to_string(n_elements - 1) +
                   (pol.max_running > 0 ? "%" + std::to_string(pol.max_running) : ""));
    args.push_back("--job-name=" + opt_.job_name + "-" + tag);
    args.push_back("--output=" + (dir / (tag + "_%a.out")).string());
    if (!pol.partition.empty()) args.push_back("--partition=" + pol.partition);
    if (!pol.account.empty()) args.push_back("--account=" + pol.account);
    if (time_s > 0) args.push_back("--time=" + slurm_time(time_s));
    if (mem_mb > 0) args.push_back("--mem=" + std::to_string(long(std::ceil(mem_mb))) + "M");
    if (pol.cpus_per_task > 0) args.push_back("--cpus-per-task=" + std::to_string(pol.cpus_per_task));
    for (const auto& o : pol.sbatch_options) args.push_back(o);
    std::string error = write_error.empty() ? "" : "cannot write the array's files: " + write_error;
    std::optional<std::string> id;
    if (error.empty()) {
      id = client_.sbatch(args, script, &error);
      ++sbatch_calls_;
    }
    if (!id) {
      spdlog::error("{}", error);
      for (auto& f : sent) {
        Event e;
        e.key = f.key;
        e.attempt = f.attempt;
        e.kind = EventKind::Failed;
        e.error = error;
        early_.push_back(std::move(e));
      }
      continue;
    }
    spdlog::info("slurm: array {} ({} task(s) in {} element(s)) submitted", *id, last - first, n_elements);
    tags_.insert(tag);
    elements_ += n_elements;
    tasks_ += last - first;
    for (auto& f : sent) {
      f.element = *id + "_" + f.element;
      new_ids_.emplace_back(f.attempt, f.element);
      inflight_.emplace(f.attempt, std::move(f));
    }
  }
}

Event SlurmExecutor::finished(InFlight& f) {
  return result_event(f.key, f.attempt, f.paths, f.element);
}

SlurmVerdict classify_end(const SlurmEnd& end) {
  SlurmVerdict v;
  const std::string st = end.state.substr(0, end.state.find(' '));
  if (st == "TIMEOUT" || st == "DEADLINE") {
    v.kind = EventKind::Timeout;
    v.timeout = true;
    v.what = "Slurm ended the array element at its time limit (" + st + ")";
  } else if (st == "OUT_OF_MEMORY") {
    v.out_of_memory = true;
    v.what = "the array element ran out of memory (Slurm OUT_OF_MEMORY)";
  } else if (st == "NODE_FAIL" || st == "BOOT_FAIL" || st == "PREEMPTED") {
    v.what = "the array element's node failed or was taken (Slurm " + st + ")";
  } else if (st == "CANCELLED") {
    v.what = "the array element was cancelled outside dpiflow (Slurm CANCELLED)";
  } else if (st.empty()) {
    v.what =
        "the array element left the queue without writing the result (its end state is unknown: "
        "Slurm no longer has the record and sacct has no accounting)";
  } else {
    v.what = "the array element ended without writing the result (Slurm " + st + ")";
  }
  if (!end.exit_code.empty()) {
    const auto colon = end.exit_code.find(':');
    const std::string code = end.exit_code.substr(0, colon);
    const std::string sig = colon == std::string::npos ? "0" : end.exit_code.substr(colon + 1);
    v.what += ", exit code " + code;
    if (sig != "0") v.what += ", signal " + sig;
    if (code == "137" || sig == "9") v.what += " (SIGKILL, possibly out of memory)";
  }
  if (!end.reason.empty() && end.reason != "None") v.what += ", reason " + end.reason;
  return v;
}

// An element left the queue without this task's result: say why, from Slurm's record of it.
Event SlurmExecutor::ended(InFlight& f, const SlurmEnd& end) {
  const SlurmVerdict v = classify_end(end);
  if (v.timeout)
    time_factor_[f.key] = (time_factor_.count(f.key) ? time_factor_[f.key] : 1.0) * f.retry_time_factor;
  if (v.out_of_memory)
    mem_factor_[f.key] = (mem_factor_.count(f.key) ? mem_factor_[f.key] : 1.0) * f.retry_mem_factor;
  Event e;
  e.key = f.key;
  e.attempt = f.attempt;
  e.job_id = f.element;
  e.kind = v.kind;
  e.error = v.what;
  std::string tail = file_tail(f.paths.stderr_file);
  if (tail.empty() && !f.tag.empty()) tail = file_tail(out_file(f.tag, f.element));
  if (!tail.empty()) e.error += "\n--- stderr tail ---\n" + tail;
  return e;
}

std::vector<std::string> SlurmExecutor::arrays() const {
  std::set<std::string> a;
  for (const auto& [attempt, f] : inflight_)
    if (auto e = split_element_id(f.element)) a.insert(e->first);
  return {a.begin(), a.end()};
}

// The result files that appeared: one listing of the spool, not a stat per job (on a network file system
// each stat of a missing file is a round trip to the server).
std::vector<Event> SlurmExecutor::check_results() {
  std::vector<Event> events;
  if (inflight_.empty()) return events;
  std::set<std::string> present;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(opt_.spool, ec)) {
    const std::string n = entry.path().filename().string();
    if (n.size() > 12 && n.compare(n.size() - 12, 12, ".result.json") == 0) present.insert(n);
  }
  for (auto it = inflight_.begin(); it != inflight_.end();) {
    if (present.count(fs::path(it->second.paths.result).filename().string())) {
      events.push_back(finished(it->second));
      it = inflight_.erase(it);
    } else {
      ++it;
    }
  }
  return events;
}

std::vector<Event> SlurmExecutor::check_queue() {
  std::vector<Event> events;
  auto q = client_.queue(arrays());
  if (!q) return events;  // squeue failed this time (logged): ask again at the next interval
  seen_ = *q;
  for (auto& e : check_results()) events.push_back(std::move(e));  // written before the element left
  for (auto it = inflight_.begin(); it != inflight_.end();) {
    InFlight& f = it->second;
    if (q->count(f.element)) {
      ++it;
      continue;
    }
    const SlurmEnd end = client_.end_state(f.element);
    // A shared file system may show a new file late: an element that completed gets a grace period.
    if (end.state.rfind("COMPLETED", 0) == 0) {
      if (f.gone == Clock::time_point{}) f.gone = Clock::now();
      if (seconds_since(f.gone) < 30) {
        ++it;
        continue;
      }
    }
    events.push_back(ended(f, end));
    it = inflight_.erase(it);
  }
  return events;
}

// The files of arrays none of whose jobs is in flight any more (script, manifest, element output).
void SlurmExecutor::remove_done_arrays() {
  std::set<std::string> live;
  for (const auto& [attempt, f] : inflight_) live.insert(f.tag);
  const fs::path dir = fs::path(opt_.spool) / "slurm";
  std::error_code ec;
  for (auto it = tags_.begin(); it != tags_.end();) {
    if (live.count(*it)) {
      ++it;
      continue;
    }
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      const std::string n = entry.path().filename().string();
      if (n == *it + ".sh" || n == *it + ".tasks" || n.rfind(*it + "_", 0) == 0) fs::remove(entry.path(), ec);
    }
    it = tags_.erase(it);
  }
}

std::vector<Event> SlurmExecutor::poll(double wait_s) {
  std::vector<Event> events;
  events.swap(early_);
  if (!pending_.empty() &&
      (seconds_since(pending_since_) >= opt_.gather_s || running() >= opt_.max_in_flight))
    send_pending();
  if (seconds_since(last_queue_) >= opt_.queue_interval_s && !inflight_.empty()) {
    last_queue_ = Clock::now();
    last_results_ = last_queue_;
    for (auto& e : check_queue()) events.push_back(std::move(e));
  } else if (seconds_since(last_results_) >= 0.5) {
    last_results_ = Clock::now();
    for (auto& e : check_results()) events.push_back(std::move(e));
  }
  if (!events.empty()) remove_done_arrays();
  if (events.empty() && wait_s > 0)
    std::this_thread::sleep_for(std::chrono::duration<double>(std::min(wait_s, 0.2)));
  return events;
}

std::vector<Event> SlurmExecutor::cancel_all() {
  std::vector<Event> events;
  for (auto& j : pending_) {  // never submitted
    Event e;
    e.key = j.key;
    e.attempt = j.attempt;
    e.kind = EventKind::Cancelled;
    e.error = "cancelled before it was submitted: the run was interrupted";
    events.push_back(std::move(e));
  }
  pending_.clear();
  if (inflight_.empty()) return events;
  const auto ids = arrays();
  std::string list;
  for (const auto& a : ids) list += " " + a;
  if (opt_.detach) {
    spdlog::warn("leaving {} Slurm job(s) running (--detach; arrays{}): the next `dpiflow run` adopts them",
                 inflight_.size(), list);
    inflight_.clear();
    return events;
  }
  spdlog::warn("cancelling {} Slurm job(s): scancel{} (use `run --detach` to leave them running)",
               inflight_.size(), list);
  std::vector<std::string> elements;  // not whole arrays: an adopted array may hold jobs of another campaign
  for (const auto& [attempt, f] : inflight_) elements.push_back(f.element);
  for (std::size_t b = 0; b < elements.size(); b += 1000)
    client_.cancel({elements.begin() + std::ptrdiff_t(b),
                    elements.begin() + std::ptrdiff_t(std::min(elements.size(), b + 1000))});
  for (auto& [attempt, f] : inflight_) {
    Event e;
    e.key = f.key;
    e.attempt = f.attempt;
    e.job_id = f.element;
    e.kind = EventKind::Cancelled;
    e.error = "cancelled: the run was interrupted (scancel " + f.element + ")";
    events.push_back(std::move(e));
  }
  inflight_.clear();
  remove_done_arrays();
  return events;
}

std::vector<std::pair<std::int64_t, std::string>> SlurmExecutor::take_job_ids() {
  std::vector<std::pair<std::int64_t, std::string>> out;
  out.swap(new_ids_);
  return out;
}

std::vector<std::string> SlurmExecutor::alive(const std::vector<std::string>& job_ids) {
  std::set<std::string> a;
  for (const auto& id : job_ids)
    if (auto e = split_element_id(id)) a.insert(e->first);
  auto q = client_.queue({a.begin(), a.end()});
  if (!q)
    throw std::runtime_error(
        "cannot ask Slurm which jobs of the earlier run are still queued (squeue failed)");
  seen_ = *q;
  std::vector<std::string> out;
  for (const auto& id : job_ids)
    if (q->count(id)) out.push_back(id);
  return out;
}

void SlurmExecutor::adopt(const std::vector<Adopted>& jobs) {
  const std::string prefix = opt_.job_name + "-";
  for (const auto& j : jobs) {
    InFlight f;
    f.key = j.key;
    f.attempt = j.attempt;
    f.element = j.job_id;
    f.paths = spool_paths(opt_.spool, j.key, j.attempt);
    auto s = seen_.find(j.job_id);
    if (s != seen_.end() && s->second.job_name.rfind(prefix, 0) == 0)
      f.tag = s->second.job_name.substr(prefix.size());
    tags_.insert(f.tag);
    inflight_.emplace(f.attempt, std::move(f));
    ++adopted_;
  }
  // What earlier runs left in <spool>/slurm for arrays that are no longer queued.
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(fs::path(opt_.spool) / "slurm", ec)) {
    const std::string n = entry.path().filename().string();
    const std::string tag = n.substr(0, n.find_first_of("._"));
    if (!tags_.count(tag)) fs::remove(entry.path(), ec);
  }
  if (!jobs.empty())
    spdlog::info("slurm: adopted {} job(s) of an earlier run still in the queue", jobs.size());
}

std::string SlurmExecutor::summary() const {
  if (sbatch_calls_ == 0 && adopted_ == 0) return "";
  std::string s = "slurm: " + std::to_string(sbatch_calls_) + " sbatch call(s), " + std::to_string(tasks_) +
                  " task(s) in " + std::to_string(elements_) + " array element(s)";
  if (adopted_) s += ", " + std::to_string(adopted_) + " job(s) adopted from an earlier run";
  return s;
}

}  // namespace dpiflow::run
