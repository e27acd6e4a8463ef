// The "inline" executor: runs a task inside the coordinator process, for cheap trusted stages (noop) where a
// process round trip would dominate. No isolation: a crash here is a crash of the coordinator, and timeouts
// are not enforced. Tasks run one after the other in poll().
#pragma once
#include <deque>

#include "engine/run/executor.hpp"

namespace dpiflow::run {

class InlineExecutor : public Executor {
 public:
  explicit InlineExecutor(std::size_t queue_limit = 1000) : limit_(queue_limit) {}
  std::string name() const override { return "inline"; }
  std::size_t free_slots() const override { return queue_.size() >= limit_ ? 0 : limit_ - queue_.size(); }
  void submit(std::vector<Job> batch) override;
  std::vector<Event> poll(double wait_s) override;
  std::size_t running() const override { return queue_.size(); }
  std::vector<Event> cancel_all() override;

 private:
  std::size_t limit_;
  std::deque<Job> queue_;
};

}  // namespace dpiflow::run
