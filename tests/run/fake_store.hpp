// An in-memory RunStore for the scheduler's unit tests (the real SQLite store is tested in tests/store and
// end to end in tests/cli). It records every attempt so tests can count them.
#pragma once
#include <algorithm>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "engine/run/run_store.hpp"

namespace dpiflow::testing {

class FakeStore : public run::RunStore {
 public:
  explicit FakeStore(std::string spool) : spool_(std::move(spool)) {
    std::filesystem::create_directories(spool_);
  }
  struct Attempt {
    std::string key;
    store::AttemptInfo info;
  };
  std::string spool_dir() const override { return spool_; }
  std::unordered_set<std::string> done_keys(const std::vector<std::string>& keys) override {
    ++done_queries;
    std::unordered_set<std::string> out;
    for (const auto& k : keys)
      if (results.count(k)) out.insert(k);
    return out;
  }
  std::int64_t begin_attempt(const std::string& key, const store::AttemptInfo& info) override {
    attempts.push_back({key, info});
    return std::int64_t(attempts.size());
  }
  void end_attempt(std::int64_t attempt, const store::AttemptInfo& info) override {
    attempts.at(std::size_t(attempt - 1)).info = info;
  }
  void ingest(std::vector<store::FinishedTask>& batch) override {
    ++ingest_calls;
    for (const auto& t : batch)
      if (refuse_key == t.key) throw store::StoreError("refused " + t.key);
    for (auto& t : batch) {
      store::StoredResult r;
      r.key = t.key;
      r.result = t.output.result;
      r.tables = t.output.tables;
      r.attempt = t.attempt;
      r.inputs = attempts.at(std::size_t(t.attempt - 1)).info.inputs;  // as begin_attempt recorded it
      results[t.key] = r;
      attempts.at(std::size_t(t.attempt - 1)).info = t.info;
      attempts.at(std::size_t(t.attempt - 1)).info.status = store::AttemptStatus::Ok;
      max_batch = std::max(max_batch, batch.size());
    }
  }
  std::vector<store::LostAttempt> close_lost_attempts(const std::vector<std::int64_t>& keep) override {
    std::vector<store::LostAttempt> out;
    for (std::size_t i = 0; i < attempts.size(); ++i)
      if (attempts[i].info.status == store::AttemptStatus::Running &&
          std::find(keep.begin(), keep.end(), std::int64_t(i + 1)) == keep.end()) {
        attempts[i].info.status = store::AttemptStatus::Lost;
        out.push_back({std::int64_t(i + 1), attempts[i].key, attempts[i].info.executor,
                       attempts[i].info.job_id, attempts[i].info.inputs, attempts[i].info.start_unix});
      }
    return out;
  }
  std::vector<store::LostAttempt> running_attempts() override {
    std::vector<store::LostAttempt> out;
    for (std::size_t i = 0; i < attempts.size(); ++i)
      if (attempts[i].info.status == store::AttemptStatus::Running)
        out.push_back({std::int64_t(i + 1), attempts[i].key, attempts[i].info.executor,
                       attempts[i].info.job_id, attempts[i].info.inputs, attempts[i].info.start_unix});
    return out;
  }
  void set_job_ids(const std::vector<std::pair<std::int64_t, std::string>>& ids) override {
    for (const auto& [a, j] : ids) attempts.at(std::size_t(a - 1)).info.job_id = j;
  }
  std::optional<double> median_wall_s(const std::string& stage) override {
    median_queries.push_back(stage);
    return std::nullopt;
  }
  std::optional<store::StoredResult> load(const std::string& key) override {
    auto it = results.find(key);
    if (it == results.end()) return std::nullopt;
    return it->second;
  }

  // helpers for assertions
  int count(const std::string& key, store::AttemptStatus st) const {
    int n = 0;
    for (const auto& a : attempts)
      if (a.key == key && a.info.status == st) ++n;
    return n;
  }
  int count(store::AttemptStatus st) const {
    int n = 0;
    for (const auto& a : attempts)
      if (a.info.status == st) ++n;
    return n;
  }
  const Attempt* last_attempt(const std::string& key) const {
    for (auto it = attempts.rbegin(); it != attempts.rend(); ++it)
      if (it->key == key) return &*it;
    return nullptr;
  }

  std::string spool_;
  std::map<std::string, store::StoredResult> results;
  std::vector<Attempt> attempts;
  std::string refuse_key;
  std::vector<std::string> median_queries;  // stages whose median wall time the scheduler asked for
  int done_queries = 0, ingest_calls = 0;
  std::size_t max_batch = 0;
};

}  // namespace dpiflow::testing
