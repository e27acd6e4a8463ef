// Helpers for tests/run: hand-built workflows of noop/command tasks, temporary directories, the stage table.
#pragma once
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "../common/scratch_dir.hpp"
#include "engine/workflow.hpp"
#include "stages/registry.hpp"

namespace dpiflow::testing {

inline const StageRegistry& stages() {
  static StageRegistry r = [] {
    StageRegistry x;
    register_all_stages(x);
    return x;
  }();
  return r;
}

// A key that is a valid file name and unique per (name, index).
inline std::string fake_key(const std::string& name, int i) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%08d", i);
  return name + "-" + buf;
}

struct WfBuilder {
  Workflow wf;
  WfBuilder() {
    wf.campaign = "test";
    wf.file = "test.yaml";
  }
  // Adds a task and returns its key. Upstream given as keys.
  std::string add(const std::string& name, const std::string& stage, Json params,
                  std::vector<std::string> upstream = {}, ExecPolicy policy = {}, int min_inputs = -1) {
    if (std::find(wf.task_names.begin(), wf.task_names.end(), name) == wf.task_names.end())
      wf.task_names.push_back(name);
    TaskSpec t;
    t.key = fake_key(name, int(wf.tasks.size()));
    t.name = name;
    t.stage = stage;
    t.version = "1";
    t.params = std::move(params);
    t.labels = Json::object();
    for (const auto& u : upstream) t.upstream_names.push_back(wf.tasks[wf.index.at(u)].name);
    t.upstream = std::move(upstream);
    t.policy = policy;
    t.min_inputs = min_inputs;
    wf.index[t.key] = wf.tasks.size();
    wf.tasks.push_back(std::move(t));
    return wf.tasks.back().key;
  }
};

inline Json noop(double x, Json extra = Json::object()) {
  Json p{{"x", x}, {"sleep", 0.0}, {"fail", false}, {"crash", false}, {"nan", false}};
  for (auto& [k, v] : extra.items()) p[k] = v;
  return p;
}

}  // namespace dpiflow::testing
