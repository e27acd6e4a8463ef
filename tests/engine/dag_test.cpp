// Expansion: point to point, fan-in (group_by), pairing (match), prerequisites, labels, order, policies.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "fake_stages.hpp"

using namespace dpiflow;

namespace {

const char* kPipeline = R"(campaign: dag
store: out/dag.sqlite
tasks:
  dispersion:
    stage: dispersion
    needs: [inhaler, surface]
    match: carrier.diameter
  surface:
    stage: surface
    needs: impact
    group_by: carrier.diameter
    min_inputs: 3
  impact:
    stage: impact
    params: {drug_count: 100}
    sweep:
      carrier.diameter: [70 um, 100 um]
      velocity: [5 m/s, 10 m/s, 15 m/s]
      angle: [45 deg, 90 deg]
    executor: inline
    retries: 2
    timeout: 30 min
  inhaler:
    stage: inhaler
    sweep:
      carrier.diameter: [0.07 mm, 0.1 mm, 100 um]
      inlet_velocity: [30 m/s, 50 m/s]
)";

}  // namespace

TEST(Expand, CountsAndTopologicalOrder) {
  const auto w = fake::parse(kPipeline);
  EXPECT_EQ(w.campaign, "dag");
  EXPECT_EQ(w.store_path, "/tmp/wf/out/dag.sqlite");
  EXPECT_EQ(w.task_names, (std::vector<std::string>{"dispersion", "surface", "impact", "inhaler"}));
  EXPECT_EQ(fake::tasks_named(w, "impact").size(), 12u);
  EXPECT_EQ(fake::tasks_named(w, "coating").size(), 2u);  // one coated carrier per diameter
  EXPECT_EQ(fake::tasks_named(w, "surface").size(), 2u);
  // "0.1 mm" and "100 um" are the same value: the duplicate inhaler point is one task
  EXPECT_EQ(fake::tasks_named(w, "inhaler").size(), 4u);
  EXPECT_EQ(fake::tasks_named(w, "dispersion").size(), 4u);
  EXPECT_EQ(w.tasks.size(), 12u + 2 + 2 + 4 + 4);
  ASSERT_EQ(w.index.size(), w.tasks.size());
  for (std::size_t i = 0; i < w.tasks.size(); ++i) {
    EXPECT_EQ(w.index.at(w.tasks[i].key), i);
    ASSERT_EQ(w.tasks[i].upstream.size(), w.tasks[i].upstream_names.size());
    for (const auto& u : w.tasks[i].upstream) EXPECT_LT(w.index.at(u), i) << "upstream after its dependent";
  }
}

TEST(Expand, PrerequisiteIsSharedByEveryTaskThatDerivesTheSameParams) {
  const auto w = fake::parse(kPipeline);
  std::map<double, std::set<std::string>> coating_of_diameter;
  for (const auto* t : fake::tasks_named(w, "impact")) {
    ASSERT_FALSE(t->upstream.empty());
    EXPECT_EQ(t->upstream_names[0], "coating");
    const auto& c = w.tasks[w.index.at(t->upstream[0])];
    EXPECT_EQ(c.stage, "coating");
    EXPECT_EQ(c.params["carrier"]["diameter"], t->params["carrier"]["diameter"]);
    EXPECT_EQ(c.params["drug_count"], 100);
    EXPECT_FALSE(c.params.contains("velocity"));  // derived: carrier, drug and coating parameters only
    coating_of_diameter[t->params["carrier"]["diameter"].get<double>()].insert(c.key);
  }
  ASSERT_EQ(coating_of_diameter.size(), 2u);
  for (const auto& [d, keys] : coating_of_diameter) EXPECT_EQ(keys.size(), 1u) << d;
}

TEST(Expand, GroupByGathersEveryTaskWithTheSameValue) {
  const auto w = fake::parse(kPipeline);
  for (const auto* s : fake::tasks_named(w, "surface")) {
    ASSERT_EQ(s->upstream.size(), 6u);  // 3 velocities x 2 angles
    EXPECT_EQ(s->min_inputs, 3);
    const double d = s->labels.at("carrier.diameter").get<double>();
    EXPECT_EQ(s->labels.size(), 1u);
    EXPECT_TRUE(std::is_sorted(s->upstream.begin(), s->upstream.end()));
    for (std::size_t k = 0; k < s->upstream.size(); ++k) {
      const auto& u = w.tasks[w.index.at(s->upstream[k])];
      EXPECT_EQ(u.name, "impact");
      EXPECT_EQ(s->upstream_names[k], "impact");
      EXPECT_EQ(u.labels.at("carrier.diameter").get<double>(), d);
    }
  }
}

TEST(Expand, MatchPairsOnCanonicalValues) {
  const auto w = fake::parse(kPipeline);
  for (const auto* t : fake::tasks_named(w, "dispersion")) {
    ASSERT_EQ(t->upstream.size(), 2u);
    EXPECT_EQ(t->upstream_names, (std::vector<std::string>{"inhaler", "surface"}));
    const auto& inh = w.tasks[w.index.at(t->upstream[0])];
    const auto& srf = w.tasks[w.index.at(t->upstream[1])];
    EXPECT_EQ(inh.name, "inhaler");
    EXPECT_EQ(srf.name, "surface");
    EXPECT_EQ(inh.labels.at("carrier.diameter"), srf.labels.at("carrier.diameter"));
    EXPECT_EQ(t->labels, inh.labels);  // match carries the first upstream's labels
    EXPECT_TRUE(t->labels.contains("inlet_velocity"));
    EXPECT_EQ(t->min_inputs, -1);
  }
}

TEST(Expand, PointToPointCarriesLabelsAndPolicies) {
  const char* yaml = R"(campaign: p2p
tasks:
  impact:
    stage: impact
    params: {carrier.diameter: 100 um}
    sweep: {velocity: [5, 10]}
    executor: inline
    retries: 2
    timeout: 1.5 h
  after:
    stage: dispersion
    needs: impact
    sweep: {bins: [4, 8]}
)";
  const auto w = fake::parse(yaml);
  EXPECT_EQ(w.store_path, "/tmp/wf/results/p2p.sqlite");
  const auto imp = fake::tasks_named(w, "impact");
  ASSERT_EQ(imp.size(), 2u);
  EXPECT_EQ(imp[0]->policy.executor, "inline");
  EXPECT_EQ(imp[0]->policy.retries, 2);
  EXPECT_DOUBLE_EQ(imp[0]->policy.timeout_s, 5400);
  const auto after = fake::tasks_named(w, "after");
  ASSERT_EQ(after.size(), 4u);  // each impact x own sweep
  std::set<std::string> seen;
  for (const auto* t : after) {
    EXPECT_EQ(t->policy.executor, "local");
    ASSERT_EQ(t->upstream.size(), 1u);
    const auto& u = w.tasks[w.index.at(t->upstream[0])];
    EXPECT_EQ(t->labels.at("velocity"), u.labels.at("velocity"));
    EXPECT_TRUE(t->labels.contains("bins"));
    seen.insert(t->labels.dump());
  }
  EXPECT_EQ(seen.size(), 4u);
}

TEST(Expand, ExecutorScalarAndMappingForms) {
  const char* yaml = R"(campaign: ex
tasks:
  plain:
    stage: surface
    executor: slurm
  full:
    stage: surface
    params: {model: a + b*v}
    retries: 1
    timeout: 10 min
    executor:
      type: slurm
      partition: gpu
      account: proj42
      time: 90 min
      mem: 2 GB
      cpus_per_task: 4
      max_running: 50
      pack: 8
      sbatch_options: [--exclusive, "--constraint=haswell"]
      retry_time_factor: 2
      retry_mem_factor: 1.5
  small:
    stage: surface
    params: {model: a}
    executor: {type: slurm, mem: 512, time: 3600}
  units:
    stage: surface
    params: {model: b}
    executor: {type: slurm, mem: 4G, time: 2 h}
  mb:
    stage: surface
    params: {model: c}
    executor: {type: slurm, mem: 500M}
  local:
    stage: surface
    params: {model: d}
    executor: {type: inline}
)";
  const auto w = fake::parse(yaml);
  auto one = [&](const std::string& name) {
    const auto ts = fake::tasks_named(w, name);
    EXPECT_EQ(ts.size(), 1u) << name;
    return ts.empty() ? ExecPolicy{} : ts[0]->policy;
  };
  const ExecPolicy plain = one("plain");
  EXPECT_EQ(plain.executor, "slurm");
  EXPECT_EQ(plain.slurm, SlurmPolicy{});  // the scalar form leaves every option to the cluster

  const ExecPolicy full = one("full");
  EXPECT_EQ(full.executor, "slurm");
  EXPECT_EQ(full.retries, 1);
  EXPECT_DOUBLE_EQ(full.timeout_s, 600);
  EXPECT_EQ(full.slurm.partition, "gpu");
  EXPECT_EQ(full.slurm.account, "proj42");
  EXPECT_DOUBLE_EQ(full.slurm.time_s, 5400);  // 90 min
  EXPECT_DOUBLE_EQ(full.slurm.mem_mb, 2048);  // 2 GB: binary, as Slurm's --mem counts
  EXPECT_EQ(full.slurm.cpus_per_task, 4);
  EXPECT_EQ(full.slurm.max_running, 50);
  EXPECT_EQ(full.slurm.pack, 8);
  EXPECT_EQ(full.slurm.sbatch_options, (std::vector<std::string>{"--exclusive", "--constraint=haswell"}));
  EXPECT_DOUBLE_EQ(full.slurm.retry_time_factor, 2);
  EXPECT_DOUBLE_EQ(full.slurm.retry_mem_factor, 1.5);

  const ExecPolicy small = one("small");
  EXPECT_DOUBLE_EQ(small.slurm.mem_mb, 512);   // a bare number is MB
  EXPECT_DOUBLE_EQ(small.slurm.time_s, 3600);  // a bare number is seconds
  EXPECT_EQ(small.slurm.pack, 1);
  EXPECT_DOUBLE_EQ(small.slurm.retry_time_factor, 1);
  const ExecPolicy units = one("units");
  EXPECT_DOUBLE_EQ(units.slurm.mem_mb, 4096);
  EXPECT_DOUBLE_EQ(units.slurm.time_s, 7200);
  EXPECT_DOUBLE_EQ(one("mb").slurm.mem_mb, 500);
  EXPECT_EQ(one("local").executor, "inline");
  EXPECT_EQ(one("local").slurm, SlurmPolicy{});
}

TEST(Expand, CampaignExecutorIsTheDefaultAndATasksOwnReplacesIt) {
  const char* yaml = R"(campaign: ex
executor:
  type: slurm
  partition: batch
  account: proj42
  pack: 4
tasks:
  inherits:
    stage: impact
    params: {carrier.diameter: 100 um, velocity: 5}
  local:
    stage: surface
    executor: local
  other:
    stage: surface
    params: {model: a}
    executor: {type: slurm, partition: gpu}
)";
  const auto w = fake::parse(yaml);
  const auto inh = fake::tasks_named(w, "inherits");
  ASSERT_EQ(inh.size(), 1u);
  EXPECT_EQ(inh[0]->policy.executor, "slurm");
  EXPECT_EQ(inh[0]->policy.slurm.partition, "batch");
  EXPECT_EQ(inh[0]->policy.slurm.account, "proj42");
  EXPECT_EQ(inh[0]->policy.slurm.pack, 4);
  // the prerequisite (coating) runs under the policy of the task that needs it
  const auto coat = fake::tasks_named(w, "coating");
  ASSERT_EQ(coat.size(), 1u);
  EXPECT_EQ(coat[0]->policy.executor, "slurm");
  EXPECT_EQ(coat[0]->policy.slurm, inh[0]->policy.slurm);
  const auto loc = fake::tasks_named(w, "local");
  ASSERT_EQ(loc.size(), 1u);
  EXPECT_EQ(loc[0]->policy.executor, "local");
  EXPECT_EQ(loc[0]->policy.slurm, SlurmPolicy{});
  // whole replacement, not a merge: `other` keeps none of the campaign's account or pack
  const auto oth = fake::tasks_named(w, "other");
  ASSERT_EQ(oth.size(), 1u);
  EXPECT_EQ(oth[0]->policy.executor, "slurm");
  EXPECT_EQ(oth[0]->policy.slurm.partition, "gpu");
  EXPECT_EQ(oth[0]->policy.slurm.account, "");
  EXPECT_EQ(oth[0]->policy.slurm.pack, 1);
}

TEST(Expand, ExecutorPolicyIsNotPartOfTheTaskKeys) {
  const char* tasks = R"(tasks:
  impact:
    stage: impact
    params: {carrier.diameter: 100 um}
    sweep: {velocity: [5, 10]}
  surface:
    stage: surface
    needs: impact
    group_by: carrier.diameter
)";
  const char* with_slurm = R"(tasks:
  impact:
    stage: impact
    params: {carrier.diameter: 100 um}
    sweep: {velocity: [5, 10]}
    retries: 3
    timeout: 1 h
    executor:
      type: slurm
      partition: gpu
      time: 2 h
      mem: 8 GB
      cpus_per_task: 2
      pack: 16
      sbatch_options: [--exclusive]
      retry_mem_factor: 2
  surface:
    stage: surface
    needs: impact
    group_by: carrier.diameter
    executor: inline
)";
  const auto a = fake::parse(std::string("campaign: k\n") + tasks);
  const auto b = fake::parse(std::string("campaign: k\n") + with_slurm);
  const auto c =
      fake::parse(std::string("campaign: k\nexecutor: {type: slurm, account: x, max_running: 3}\n") + tasks);
  ASSERT_EQ(a.tasks.size(), 4u);  // 2 impacts, their coating, 1 surface
  ASSERT_EQ(b.tasks.size(), a.tasks.size());
  ASSERT_EQ(c.tasks.size(), a.tasks.size());
  for (std::size_t i = 0; i < a.tasks.size(); ++i) {
    EXPECT_EQ(a.tasks[i].key, b.tasks[i].key) << a.tasks[i].name;
    EXPECT_EQ(a.tasks[i].key, c.tasks[i].key) << a.tasks[i].name;
    EXPECT_EQ(a.tasks[i].upstream, b.tasks[i].upstream);
  }
  EXPECT_EQ(fake::tasks_named(b, "impact")[0]->policy.slurm.pack, 16);  // the policies did differ
  EXPECT_EQ(fake::tasks_named(c, "surface")[0]->policy.slurm.max_running, 3);
}

TEST(Expand, StorePaths) {
  auto r = fake::registry();
  const char* abs = "campaign: c\nstore: /data/x.sqlite\ntasks: {a: {stage: surface}}\n";
  EXPECT_EQ(parse_workflow(abs, "wf/a.yaml", r).store_path, "/data/x.sqlite");
  const char* rel = "campaign: c\nstore: ../x.sqlite\ntasks: {a: {stage: surface}}\n";
  EXPECT_EQ(parse_workflow(rel, "wf/sub/a.yaml", r).store_path, "wf/x.sqlite");
  const char* def = "campaign: c\ntasks: {a: {stage: surface}}\n";
  EXPECT_EQ(parse_workflow(def, "a.yaml", r).store_path, "results/c.sqlite");
}

TEST(Expand, SameTaskTwiceIsOneTask) {
  // two workflow tasks with the same stage and parameters are the same computation
  const char* yaml = "campaign: c\ntasks:\n  a: {stage: surface}\n  b: {stage: surface}\n";
  const auto w = fake::parse(yaml);
  EXPECT_EQ(w.tasks.size(), 1u);
}

TEST(Expand, BroadcastOfASingleTaskAndAmbiguousNeeds) {
  const char* ok = R"(campaign: c
tasks:
  inh: {stage: inhaler, sweep: {carrier.diameter: [70 um, 100 um]}}
  one: {stage: surface}
  d: {stage: dispersion, needs: [inh, one]}
)";
  const auto w = fake::parse(ok);
  for (const auto* t : fake::tasks_named(w, "d")) {
    ASSERT_EQ(t->upstream.size(), 2u);
    EXPECT_EQ(w.tasks[w.index.at(t->upstream[1])].name, "one");
  }
  const char* bad = R"(campaign: c
tasks:
  inh: {stage: inhaler, sweep: {carrier.diameter: [70 um, 100 um]}}
  many: {stage: surface, sweep: {model: [a, b]}}
  d: {stage: dispersion, needs: [inh, many]}
)";
  const auto p = fake::problems(bad);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].line, 5);
  EXPECT_NE(p[0].message.find("match"), std::string::npos) << p[0].format();
}

TEST(Expand, MaterialsAndSetsResolveIntoParams) {
  const char* yaml = R"(campaign: m
materials:
  big_lactose: {material: lactose, density: 1600}
sets:
  fast: {velocity: 20 m/s, angle: 30 deg}
tasks:
  a:
    stage: impact
    params:
      use: fast
      carrier: {material: lactose, diameter: 100 um}
  b:
    stage: impact
    params:
      use: fast
      carrier: {material: big_lactose, diameter: 100 um, youngs_modulus: 5 GPa}
  c:
    stage: impact
    params: {velocity: 3, carrier.diameter: 100 um}
    sweep: {carrier.material: [lactose, mannitol]}
)";
  const auto w = fake::parse(yaml);
  const auto a = fake::tasks_named(w, "a");
  ASSERT_EQ(a.size(), 1u);
  EXPECT_DOUBLE_EQ(a[0]->params["carrier"]["density"].get<double>(), 1590);        // stage preset
  EXPECT_DOUBLE_EQ(a[0]->params["carrier"]["youngs_modulus"].get<double>(), 4e9);  // stage preset, with units
  EXPECT_DOUBLE_EQ(a[0]->params["velocity"].get<double>(), 20);                    // from the set
  EXPECT_FALSE(a[0]->params["carrier"].contains("material"));                      // resolved away
  const auto b = fake::tasks_named(w, "b");
  EXPECT_DOUBLE_EQ(b[0]->params["carrier"]["density"].get<double>(), 1600);        // workflow material first
  EXPECT_DOUBLE_EQ(b[0]->params["carrier"]["youngs_modulus"].get<double>(), 5e9);  // explicit key wins
  const auto c = fake::tasks_named(w, "c");
  ASSERT_EQ(c.size(), 2u);
  std::map<std::string, double> density;
  for (const auto* t : c)
    density[t->labels.at("carrier.material").get<std::string>()] = t->params["carrier"]["density"];
  EXPECT_DOUBLE_EQ(density.at("lactose"), 1590);
  EXPECT_DOUBLE_EQ(density.at("mannitol"), 1490);
}

TEST(Expand, OpenParamsAcceptAnyKey) {
  const char* yaml = R"(campaign: o
tasks:
  run:
    stage: open
    params: {command: [python3, sim.py], anything: {nested: 1.5, list: [1, two]}, flag: true}
    sweep: {x: [1, 2, 3]}
)";
  const auto w = fake::parse(yaml);
  ASSERT_EQ(w.tasks.size(), 3u);
  EXPECT_EQ(w.tasks[0].params["command"], (Json{"python3", "sim.py"}));
  EXPECT_EQ(w.tasks[0].params["anything"]["list"], (Json{1, "two"}));
  EXPECT_EQ(w.tasks[0].params["flag"], true);
  EXPECT_EQ(w.tasks[0].params["x"], 1);
}
