// PlanSource over a read-only store (header-only: only the CLI links the SQLite store), or nothing.
#pragma once
#include "engine/run/plan.hpp"
#include "store/store.hpp"

namespace dpiflow::run {

class StorePlanSource : public PlanSource {
 public:
  explicit StorePlanSource(store::Store* s) : s_(s) {}  // nullptr: the store does not exist yet
  std::unordered_set<std::string> done_keys(const std::vector<std::string>& keys) override {
    return s_ ? s_->done_keys(keys) : std::unordered_set<std::string>{};
  }
  std::vector<store::StoredResult> tasks_of_stage(const std::string& stage) override {
    return s_ ? s_->tasks_of_stage(stage, false) : std::vector<store::StoredResult>{};
  }
  std::unordered_map<std::string, std::string> partial_results(
      const std::vector<std::string>& keys) override {
    return s_ ? s_->partial_results(keys) : std::unordered_map<std::string, std::string>{};
  }
  std::optional<double> median_wall_s(const std::string& stage) override {
    return s_ ? s_->median_wall_s(stage) : std::nullopt;
  }

 private:
  store::Store* s_;
};

}  // namespace dpiflow::run
