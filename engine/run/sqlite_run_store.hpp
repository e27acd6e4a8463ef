// RunStore over the real store (header-only, so that only code that uses it links the SQLite store).
#pragma once
#include "engine/run/run_store.hpp"
#include "store/store.hpp"

namespace dpiflow::run {

class SqliteRunStore : public RunStore {
 public:
  explicit SqliteRunStore(store::Store& s) : s_(s) {}
  std::string spool_dir() const override { return s_.spool_dir(); }
  std::unordered_set<std::string> done_keys(const std::vector<std::string>& keys) override {
    return s_.done_keys(keys);
  }
  std::int64_t begin_attempt(const std::string& key, const store::AttemptInfo& info) override {
    return s_.begin_attempt(key, info);
  }
  std::vector<std::int64_t> begin_attempts(
      const std::vector<std::pair<std::string, store::AttemptInfo>>& starts) override {
    return s_.begin_attempts(starts);
  }
  void end_attempt(std::int64_t attempt, const store::AttemptInfo& info) override {
    s_.end_attempt(attempt, info);
  }
  void ingest(std::vector<store::FinishedTask>& batch) override { s_.ingest(batch); }
  std::vector<store::LostAttempt> close_lost_attempts(const std::vector<std::int64_t>& keep) override {
    return s_.close_lost_attempts(keep);
  }
  std::vector<store::LostAttempt> running_attempts() override { return s_.running_attempts(); }
  void set_job_ids(const std::vector<std::pair<std::int64_t, std::string>>& ids) override {
    s_.set_job_ids(ids);
  }
  std::optional<store::StoredResult> load(const std::string& key) override { return s_.load(key); }
  std::unordered_map<std::string, store::ResultIdentity> result_identities(
      const std::vector<std::string>& keys) override {
    return s_.result_identities(keys);
  }
  std::unordered_map<std::string, std::string> partial_results(
      const std::vector<std::string>& keys) override {
    return s_.partial_results(keys);
  }
  std::optional<double> median_wall_s(const std::string& stage) override { return s_.median_wall_s(stage); }

 private:
  store::Store& s_;
};

}  // namespace dpiflow::run
