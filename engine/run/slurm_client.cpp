#include "engine/run/slurm_client.hpp"

#include <sstream>

#include <spdlog/spdlog.h>

#include "engine/run/program.hpp"

namespace dpiflow::run {
namespace {

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  std::size_t b = 0;
  while (b < s.size() && s[b] == ' ') ++b;
  return s.substr(b);
}

std::string join(const std::vector<std::string>& v, char sep) {
  std::string s;
  for (const auto& x : v) {
    if (!s.empty()) s += sep;
    s += x;
  }
  return s;
}

}  // namespace

std::optional<std::pair<std::string, std::string>> split_element_id(const std::string& id) {
  const auto u = id.find('_');
  if (u == std::string::npos || u == 0 || u + 1 >= id.size()) return std::nullopt;
  for (std::size_t i = 0; i < id.size(); ++i)
    if (i != u && (id[i] < '0' || id[i] > '9')) return std::nullopt;
  return std::make_pair(id.substr(0, u), id.substr(u + 1));
}

std::map<std::string, std::string> parse_scontrol_line(const std::string& line) {
  std::map<std::string, std::string> out;
  std::istringstream in(line);
  for (std::string w; in >> w;) {
    const auto eq = w.find('=');
    if (eq != std::string::npos) out[w.substr(0, eq)] = w.substr(eq + 1);
  }
  return out;
}

bool SlurmClient::available(std::string* why) const {
  if (!on_path("sbatch") || !on_path("squeue") || !on_path("scontrol")) {
    if (why) *why = "the Slurm client programs (sbatch, squeue, scontrol) are not on PATH";
    return false;
  }
  auto r = run_program({"scontrol", "ping"}, std::min(timeout_s, 10.0));
  if (!r.ok()) {
    if (why) *why = "no Slurm controller answers (scontrol ping: " + trim(r.out) + ")";
    return false;
  }
  return true;
}

int SlurmClient::max_array_size() const {
  auto r = run_program({"scontrol", "show", "config"}, timeout_s);
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("MaxArraySize", 0) != 0) continue;
    const auto eq = line.find('=');
    if (eq == std::string::npos) break;
    try {
      return std::max(1, std::stoi(line.substr(eq + 1)));
    } catch (const std::exception&) {
      break;
    }
  }
  return 1001;
}

std::optional<std::string> SlurmClient::sbatch(const std::vector<std::string>& args,
                                               const std::string& script, std::string* error) const {
  std::vector<std::string> argv{"sbatch", "--parsable"};
  argv.insert(argv.end(), args.begin(), args.end());
  argv.push_back(script);
  auto r = run_program(argv, timeout_s);
  const std::string out = trim(r.out);
  // --parsable prints "JOBID" or "JOBID;CLUSTER" (warnings may come first, on their own lines)
  const std::string last =
      out.substr(out.find_last_of('\n') == std::string::npos ? 0 : out.find_last_of('\n') + 1);
  const std::string id = last.substr(0, last.find(';'));
  const bool numeric = !id.empty() && id.find_first_not_of("0123456789") == std::string::npos;
  if (!r.ok() || !numeric) {
    *error = "sbatch failed" + std::string(r.timed_out ? " (timed out)" : "") + ": " + out;
    return std::nullopt;
  }
  return id;
}

std::optional<std::map<std::string, SlurmQueueEntry>> SlurmClient::queue(
    const std::vector<std::string>& arrays) const {
  std::map<std::string, SlurmQueueEntry> out;
  if (arrays.empty()) return out;
  // The user's jobs, filtered here: `squeue -j` fails outright when one of the ids has left the queue.
  auto r = run_program({"squeue", "--me", "-h", "-r", "-o", "%F|%K|%T|%j"}, timeout_s);
  if (!r.ok()) {
    spdlog::warn("squeue failed: {}", trim(r.out));
    return std::nullopt;
  }
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> f;
    std::istringstream ls(line);
    for (std::string x; std::getline(ls, x, '|');) f.push_back(x);
    if (f.size() < 4) continue;
    bool ours = false;
    for (const auto& a : arrays) ours = ours || a == f[0];
    if (ours) out[f[0] + "_" + f[1]] = SlurmQueueEntry{f[2], f[3]};
  }
  return out;
}

SlurmEnd SlurmClient::end_state(const std::string& element) const {
  SlurmEnd e;
  auto r = run_program({"scontrol", "show", "job", "-o", element}, timeout_s);
  if (r.ok()) {
    std::istringstream in(r.out);
    for (std::string line; std::getline(in, line);) {
      auto kv = parse_scontrol_line(line);
      const auto id = kv["ArrayJobId"] + "_" + kv["ArrayTaskId"];
      if (id != element && kv["JobId"] != element) continue;
      e.state = kv["JobState"];
      e.exit_code = kv["ExitCode"];
      e.reason = kv["Reason"];
      return e;
    }
  }
  if (on_path("sacct")) {  // where accounting exists, it keeps the record after scontrol forgot the job
    auto a = run_program({"sacct", "-n", "-P", "-X", "-j", element, "-o", "State,ExitCode"}, timeout_s);
    if (a.ok()) {
      std::istringstream in(a.out);
      std::string line;
      if (std::getline(in, line) && !line.empty()) {
        const auto bar = line.find('|');
        e.state = line.substr(0, line.find(' '));
        if (bar != std::string::npos) {
          e.state = line.substr(0, std::min(bar, line.find(' ')));
          e.exit_code = trim(line.substr(bar + 1));
        }
      }
    }
  }
  return e;
}

void SlurmClient::cancel(const std::vector<std::string>& ids) const {
  if (ids.empty()) return;
  std::vector<std::string> argv{"scancel"};
  argv.insert(argv.end(), ids.begin(), ids.end());
  auto r = run_program(argv, timeout_s);
  if (!r.ok()) spdlog::warn("scancel {} failed: {}", join(ids, ' '), trim(r.out));
}

}  // namespace dpiflow::run
