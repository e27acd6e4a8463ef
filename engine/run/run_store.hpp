// What the scheduler needs from the store, as an interface: the real SQLite store (store/store.hpp, adapted
// in sqlite_run_store.hpp) in production, an in-memory one in the scheduler's unit tests.
#pragma once
#include <optional>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "store/store.hpp"

namespace dpiflow::run {

class RunStore {
 public:
  virtual ~RunStore() = default;
  virtual std::string spool_dir() const = 0;
  virtual std::unordered_set<std::string> done_keys(const std::vector<std::string>& keys) = 0;
  virtual std::int64_t begin_attempt(const std::string& key, const store::AttemptInfo& info) = 0;
  // Many at once (the real store: one transaction); ids in input order.
  virtual std::vector<std::int64_t> begin_attempts(
      const std::vector<std::pair<std::string, store::AttemptInfo>>& starts) {
    std::vector<std::int64_t> ids;
    ids.reserve(starts.size());
    for (const auto& [key, info] : starts) ids.push_back(begin_attempt(key, info));
    return ids;
  }
  virtual void end_attempt(std::int64_t attempt, const store::AttemptInfo& info) = 0;
  virtual void ingest(std::vector<store::FinishedTask>& batch) = 0;
  // Attempts left running; `keep` (attempts the coordinator adopts) stay so.
  virtual std::vector<store::LostAttempt> close_lost_attempts(const std::vector<std::int64_t>& keep) = 0;
  virtual std::vector<store::LostAttempt> running_attempts() { return {}; }
  virtual void set_job_ids(const std::vector<std::pair<std::int64_t, std::string>>& /*ids*/) {}
  virtual std::optional<store::StoredResult> load(const std::string& key) = 0;
  // The stored results among `keys`: the attempt that produced each, and its inputs if it is partial.
  virtual std::unordered_map<std::string, store::ResultIdentity> result_identities(
      const std::vector<std::string>& keys) {
    std::unordered_map<std::string, store::ResultIdentity> out;
    for (const auto& k : keys)
      if (auto r = load(k)) out.emplace(k, store::ResultIdentity{r->attempt, r->inputs});
    return out;
  }
  // The partial results among `keys`: key -> the inputs it was computed from.
  virtual std::unordered_map<std::string, std::string> partial_results(const std::vector<std::string>& keys) {
    std::unordered_map<std::string, std::string> out;
    for (auto& [k, id] : result_identities(keys))
      if (id.partial()) out.emplace(k, id.inputs);
    return out;
  }
  // Median wall seconds of the stage's ok attempts (the progress line's ETA); nullopt if unknown.
  virtual std::optional<double> median_wall_s(const std::string& /*stage*/) { return std::nullopt; }
};

}  // namespace dpiflow::run
