// Bad input: every problem is reported at once, each with file:line:column, the key path and a useful
// message.
#include <gtest/gtest.h>

#include <algorithm>

#include "fake_stages.hpp"

using namespace dpiflow;

namespace {

// The one problem whose path is `path` (fails the test if there is none).
Diagnostic find(const std::vector<Diagnostic>& ds, const std::string& path) {
  for (const auto& d : ds)
    if (d.path == path) return d;
  std::string all;
  for (const auto& d : ds) all += "\n  " + d.format();
  ADD_FAILURE() << "no problem at " << path << "; got:" << all;
  return {};
}

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

}  // namespace

TEST(BadInput, MalformedYamlReportsItsLine) {
  const char* yaml = "campaign: x\ntasks:\n  a: {stage: impact\n  b: 3\n";
  const auto p = fake::problems(yaml);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].file, "/tmp/wf/test.yaml");
  EXPECT_GE(p[0].line, 3);
  EXPECT_GT(p[0].column, 0);
  EXPECT_TRUE(has(p[0].message, "malformed YAML")) << p[0].format();
  EXPECT_TRUE(has(p[0].format(), "/tmp/wf/test.yaml:" + std::to_string(p[0].line) + ":"));
}

TEST(BadInput, UnknownKeysWithHints) {
  const char* yaml = R"(campaign: x
taks: {}
tasks:
  impact:
    stage: impact
    parms: {}
    params:
      velocty: 5 m/s
      carrier: {diamter: 100 um, diameter: 100 um}
)";
  const auto p = fake::problems(yaml);
  auto d = find(p, "taks");
  EXPECT_EQ(d.line, 2);
  EXPECT_EQ(d.column, 1);
  EXPECT_TRUE(has(d.message, "did you mean 'tasks'?")) << d.format();
  d = find(p, "tasks.impact.parms");
  EXPECT_EQ(d.line, 6);
  EXPECT_EQ(d.column, 5);
  EXPECT_TRUE(has(d.message, "did you mean 'params'?")) << d.format();
  d = find(p, "tasks.impact.params.velocty");
  EXPECT_EQ(d.line, 8);
  EXPECT_EQ(d.column, 7);
  EXPECT_TRUE(has(d.message, "unknown parameter 'velocty'")) << d.format();
  EXPECT_TRUE(has(d.message, "did you mean 'velocity'?")) << d.format();
  d = find(p, "tasks.impact.params.carrier.diamter");
  EXPECT_EQ(d.line, 9);
  EXPECT_EQ(d.column, 17);
  EXPECT_TRUE(has(d.message, "did you mean 'carrier.diameter'?")) << d.format();
  // velocity is required and was misspelled: also reported
  d = find(p, "tasks.impact.params.velocity");
  EXPECT_TRUE(has(d.message, "missing required parameter 'velocity'")) << d.format();
  EXPECT_EQ(d.line, 8);  // at the params mapping
}

TEST(BadInput, WrongUnitOutOfRangeWrongTypeInSweeps) {
  const char* yaml = R"(campaign: x
tasks:
  impact:
    stage: impact
    params:
      carrier.diameter: 100 m/s
      orientation: 1.5
      adhesion: maybe
      contact: jkrr
      drug_count: 0
    sweep:
      velocity: [5 m/s, 10 m/s, 80 m/s, 12 furlong]
      angle: [45 deg, 45, 2 rad]
)";
  const auto p = fake::problems(yaml);
  auto d = find(p, "tasks.impact.params.carrier.diameter");
  EXPECT_EQ(d.line, 6);
  EXPECT_EQ(d.column, 25);
  EXPECT_EQ(d.message, "unit 'm/s' is a velocity, expected a length (m)");
  d = find(p, "tasks.impact.params.orientation");
  EXPECT_EQ(d.line, 7);
  EXPECT_TRUE(has(d.message, "expected an integer, got '1.5'")) << d.format();
  d = find(p, "tasks.impact.params.adhesion");
  EXPECT_TRUE(has(d.message, "expected true or false")) << d.format();
  d = find(p, "tasks.impact.params.contact");
  EXPECT_TRUE(has(d.message, "did you mean 'jkr'?")) << d.format();
  d = find(p, "tasks.impact.params.drug_count");
  EXPECT_TRUE(has(d.message, "drug_count 0 is outside [1, 1e+07]")) << d.format();
  d = find(p, "tasks.impact.sweep.velocity[2]");
  EXPECT_EQ(d.line, 12);
  EXPECT_EQ(d.column, 33);
  EXPECT_EQ(d.message, "velocity 80 m/s is outside [0 m/s, 60 m/s]");
  d = find(p, "tasks.impact.sweep.velocity[3]");
  EXPECT_TRUE(has(d.message, "unknown unit 'furlong'")) << d.format();
  d = find(p, "tasks.impact.sweep.angle[1]");
  EXPECT_EQ(d.line, 13);
  EXPECT_EQ(d.column, 23);
  EXPECT_TRUE(has(d.message, "angle 2578.31 deg is outside [0 deg, 90 deg]")) << d.format();
  EXPECT_TRUE(has(d.message, "bare numbers are SI (rad); did you mean '45 deg'?")) << d.format();
  d = find(p, "tasks.impact.sweep.angle[2]");
  EXPECT_FALSE(has(d.message, "bare numbers")) << d.format();  // it had a unit
  // each bad sweep value is reported once, not once per task that contains it
  int count = 0;
  for (const auto& x : p) count += x.path == "tasks.impact.sweep.velocity[2]";
  EXPECT_EQ(count, 1);
}

TEST(BadInput, BadNeedsCyclesAndStages) {
  const char* yaml = R"(campaign: x
tasks:
  a: {stage: surface, needs: c}
  b: {stage: surfce}
  c: {stage: dispersion, needs: d}
  d: {stage: dispersion, needs: [c]}
  e: {stage: dispersion, needs: impcat}
  impact: {stage: impact, params: {velocity: 1, carrier.diameter: 100 um}}
  f: {stage: surface, needs: impact, group_by: carrier.diamter}
)";
  const auto p = fake::problems(yaml);
  auto d = find(p, "tasks.b.stage");
  EXPECT_EQ(d.line, 4);
  EXPECT_TRUE(has(d.message, "unknown stage 'surfce' (did you mean 'surface'?)")) << d.format();
  d = find(p, "tasks.e.needs");
  EXPECT_EQ(d.line, 7);
  EXPECT_TRUE(has(d.message, "did you mean 'impact'?")) << d.format();
  bool cycle = false;
  for (const auto& x : p)
    if (has(x.message, "dependency cycle: c -> d -> c") || has(x.message, "dependency cycle: d -> c -> d")) {
      cycle = true;
      EXPECT_GE(x.line, 5);
      EXPECT_LE(x.line, 6);
    }
  EXPECT_TRUE(cycle);
  d = find(p, "tasks.f.group_by");
  EXPECT_EQ(d.line, 9);
  EXPECT_TRUE(has(d.message, "no task of 'impact' has a value for 'carrier.diamter'")) << d.format();
}

TEST(BadInput, SweepFormsAndTaskKeys) {
  const char* yaml = R"(campaign: x
tasks:
  a:
    stage: impact
    params: {carrier.diameter: 100 um}
    sweep:
      zip: {velocity: [1, 2, 3], angle: [1 deg, 2 deg]}
  b:
    stage: impact
    params: {carrier.diameter: 100 um, velocity: 1}
    sweep: {latin_hypercube: {samples: 4, ranges: {angle: [10 deg, 5 deg]}}}
    executor: lokal
    retries: -1
    timeout: 5 m
  c:
    stage: impact
    params: {carrier.diameter: 100 um}
    sweep: {velocty: [1, 2], velocity: 3}
  d:
    stage: surface
    min_inputs: 2
    match: x
)";
  const auto p = fake::problems(yaml);
  auto d = find(p, "tasks.a.sweep.zip.angle");
  EXPECT_EQ(d.line, 7);
  EXPECT_TRUE(has(d.message, "zip: 'angle' has 2 values but 'velocity' has 3")) << d.format();
  d = find(p, "tasks.b.sweep.latin_hypercube");
  EXPECT_TRUE(has(d.message, "missing 'seed'")) << d.format();
  d = find(p, "tasks.b.executor");
  EXPECT_TRUE(has(d.message, "did you mean 'local'?")) << d.format();
  d = find(p, "tasks.b.retries");
  EXPECT_TRUE(has(d.message, "at least 0")) << d.format();
  d = find(p, "tasks.b.timeout");
  EXPECT_TRUE(has(d.message, "is a length, expected a time")) << d.format();
  d = find(p, "tasks.c.sweep.velocty");
  EXPECT_EQ(d.line, 18);
  EXPECT_TRUE(has(d.message, "did you mean 'velocity'?")) << d.format();
  d = find(p, "tasks.c.sweep.velocity");
  EXPECT_TRUE(has(d.message, "swept values must be a list")) << d.format();
  d = find(p, "tasks.d.min_inputs");
  EXPECT_TRUE(has(d.message, "fan-in")) << d.format();
  d = find(p, "tasks.d.match");
  EXPECT_TRUE(has(d.message, "without `needs`")) << d.format();
}

TEST(BadInput, TopLevelMaterialsAndDuplicates) {
  const char* yaml = R"(tasks:
  a:
    stage: impact
    params:
      velocity: 1
      velocity: 2
      carrier: {diameter: 100 um, material: lactos}
)";
  const auto p = fake::problems(yaml);
  auto d = find(p, "campaign");
  EXPECT_TRUE(has(d.message, "missing `campaign:`")) << d.format();
  d = find(p, "tasks.a.params.velocity");
  EXPECT_EQ(d.line, 6);
  EXPECT_TRUE(has(d.message, "duplicate key 'velocity' (first given at line 5)")) << d.format();
  d = find(p, "tasks.a.params.carrier.material");
  EXPECT_EQ(d.line, 7);
  EXPECT_TRUE(has(d.message, "unknown material 'lactos' (did you mean 'lactose'?)")) << d.format();
}

TEST(BadInput, StageChecksAreLocatedAtTheSweptValue) {
  const char* yaml = R"(campaign: x
tasks:
  a:
    stage: impact
    params: {carrier.diameter: 100 um, angle: 0.05}
    sweep:
      velocity: [10, 55]
)";
  const auto p = fake::problems(yaml);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].path, "tasks.a.sweep.velocity[1]");
  EXPECT_EQ(p[0].line, 7);
  EXPECT_EQ(p[0].column, 22);
  EXPECT_TRUE(has(p[0].message, "grazing impacts above 50 m/s are not supported (sweep point: velocity=55)"))
      << p[0].format();
}

TEST(BadInput, SeveralProblemsAtOnceFormatted) {
  const char* yaml = R"(campaign: x
tasks:
  a:
    stage: impact
    params: {carrier.diameter: 2 mm, velocity: 5 s, angle: 100 deg, bogus: 1}
  b: {stage: inhaler, params: {carrier.diameter: 100 um, flow_rate: 2 m^3/s}}
)";
  const auto p = fake::problems(yaml);
  EXPECT_EQ(p.size(), 5u);
  for (const auto& d : p) {
    EXPECT_EQ(d.file, "/tmp/wf/test.yaml");
    EXPECT_GT(d.line, 0);
    EXPECT_GT(d.column, 0);
    EXPECT_FALSE(d.path.empty());
  }
  const auto d = find(p, "tasks.a.params.carrier.diameter");
  EXPECT_EQ(
      d.format(),
      "/tmp/wf/test.yaml:5:32: error: tasks.a.params.carrier.diameter: carrier.diameter 2000 um is outside "
      "[1 um, 1000 um]");
  EXPECT_EQ(find(p, "tasks.b.params.flow_rate").message,
            "flow_rate 120000 L/min is outside [0 L/min, 60000 L/min]");
  // and the exception text lists them all, one per line
  try {
    fake::parse(yaml);
  } catch (const InputError& e) {
    const std::string text = e.what();
    EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 4);
  }
}

TEST(BadInput, ExecutorMappingForm) {
  const char* yaml = R"(campaign: x
executor: {type: slurm, partiton: gpu}
tasks:
  a:
    stage: surface
    executor: {type: slrum}
  b:
    stage: surface
    executor:
      type: local
      partition: gpu
  c:
    stage: surface
    executor:
      type: slurm
      pack: 0
      max_running: -1
      sbatch_options: --exclusive
      mem: 2 parsecs
      time: 0
      retry_mem_factor: 0.5
      cpus_per_task: 1.5
  d:
    stage: surface
    executor: {partition: gpu}
  e:
    stage: surface
    executor: [slurm]
)";
  const auto p = fake::problems(yaml);
  // each message carries file:line:column and the key path
  auto at = [](const Diagnostic& d, int line, int column) {
    EXPECT_EQ(d.line, line) << d.format();
    EXPECT_EQ(d.column, column) << d.format();
    EXPECT_TRUE(has(d.format(), "/tmp/wf/test.yaml:" + std::to_string(line) + ":" + std::to_string(column) +
                                    ": error: " + d.path + ": "))
        << d.format();
  };
  auto d = find(p, "executor.partiton");
  at(d, 2, 25);
  EXPECT_TRUE(has(d.message, "unknown key 'partiton' in the workflow's executor (did you mean 'partition'?)"))
      << d.format();
  d = find(p, "tasks.a.executor.type");
  at(d, 6, 22);
  EXPECT_TRUE(
      has(d.message, "executor type 'slrum' is not one of: local inline slurm (did you mean 'slurm'?)"))
      << d.format();
  d = find(p, "tasks.b.executor.partition");
  at(d, 11, 7);
  EXPECT_TRUE(has(d.message, "partition applies to executor type slurm only (this executor is 'local')"))
      << d.format();
  d = find(p, "tasks.c.executor.pack");
  at(d, 16, 13);
  EXPECT_TRUE(has(d.message, "pack must be at least 1, got 0")) << d.format();
  d = find(p, "tasks.c.executor.max_running");
  at(d, 17, 20);
  EXPECT_TRUE(has(d.message, "max_running must be at least 0, got -1")) << d.format();
  d = find(p, "tasks.c.executor.sbatch_options");
  at(d, 18, 23);
  EXPECT_TRUE(has(d.message, "sbatch_options: expected a list of strings, got '--exclusive'")) << d.format();
  d = find(p, "tasks.c.executor.mem");
  at(d, 19, 12);
  EXPECT_TRUE(has(d.message, "expected a size such as '4 GB'")) << d.format();
  d = find(p, "tasks.c.executor.time");
  at(d, 20, 13);
  EXPECT_TRUE(has(d.message, "time must be positive")) << d.format();
  d = find(p, "tasks.c.executor.retry_mem_factor");
  at(d, 21, 25);
  EXPECT_TRUE(has(d.message, "retry_mem_factor must be at least 1, got 0.5")) << d.format();
  d = find(p, "tasks.c.executor.cpus_per_task");
  at(d, 22, 22);
  EXPECT_TRUE(has(d.message, "cpus_per_task: expected an integer")) << d.format();
  d = find(p, "tasks.d.executor");
  at(d, 25, 15);
  EXPECT_TRUE(has(d.message, "the mapping form needs `type:`")) << d.format();
  d = find(p, "tasks.e.executor");
  at(d, 28, 15);
  EXPECT_TRUE(has(d.message, "expected local, inline, slurm or a mapping")) << d.format();
  EXPECT_EQ(p.size(), 12u);
}
