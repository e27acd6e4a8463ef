// Fault injection in the workers: a small campaign of every real stage (impact -> surface fan-in -> inhaler
// -> dispersion) has one worker SIGKILLed in one stage at a time (DPIFLOW_FAULT_KILL_WORKER,
// docs/running.md), is run again, and must then hold exactly the tables of an uninterrupted run, column by
// column. A killed impact makes the surface fit on 8 of its 9 impacts (min_inputs): the partial result must
// be recomputed by the resume, and so must everything computed from it.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <algorithm>
#include <map>

#include "../cli/view_tables.hpp"

namespace dpiflow::testing {
namespace {

const char* kCampaign = R"(campaign: faults
store: faults.sqlite
tasks:
  impact:
    stage: impact
    params:
      carrier: {material: lactose, diameter: 100 um}
      drug: {material: mannitol, diameter: 2 um}
      drug_fraction_scale: 0.05
      stiffness: reduced
    sweep:
      velocity: [2 m/s, 8 m/s, 16 m/s]
      angle: [15 deg, 45 deg, 90 deg]
  surface:
    stage: surface
    needs: impact
    group_by: carrier.diameter
    min_inputs: 8
  inhaler:
    stage: inhaler
    params:
      carrier: {count: 40, diameter: 100 um}
      inlet_velocity: 40 m/s
      end_time: 0.3 s
  dispersion:
    stage: dispersion
    needs: [inhaler, surface]
    match: carrier.diameter
)";

std::string store_of(const std::string& wf) {
  return (std::filesystem::path(wf).parent_path() / "faults.sqlite").string();
}

Tables final_tables(const std::string& wf) {
  return testing::final_tables(wf, store_of(wf));
}

std::string sql(const std::string& wf, const std::string& query) {
  return sql_cell(store_of(wf), query);
}

TEST(FaultKillWorker, EveryStageResumesToTheTablesOfAnUninterruptedRun) {
  ScratchDir ref;
  const auto ref_wf = ref.file("wf.yaml", kCampaign);
  auto r0 = dpiflow({"run", ref_wf, "-j", "2", "-q"});
  ASSERT_EQ(r0.code, 0) << r0.out << r0.err;
  const Tables want = final_tables(ref_wf);
  ASSERT_TRUE(want.count("dispersion"));

  for (const std::string stage : {"coating", "impact", "surface", "inhaler", "dispersion"}) {
    SCOPED_TRACE("worker killed in stage " + stage);
    ScratchDir d;
    const auto wf = d.file("wf.yaml", kCampaign);
    ::setenv("DPIFLOW_FAULT_KILL_WORKER", (stage + ":" + d.path + "/killed").c_str(), 1);
    auto r1 = dpiflow({"run", wf, "-j", "2", "-q"});
    ::unsetenv("DPIFLOW_FAULT_KILL_WORKER");
    ASSERT_TRUE(std::filesystem::exists(d.path + "/killed"))
        << "no worker of stage " << stage << " was killed";
    EXPECT_EQ(r1.code, 1) << r1.out << r1.err;
    EXPECT_EQ(sql(wf, "SELECT count(*) FROM attempt JOIN task USING (key) WHERE task.stage = '" + stage +
                          "' AND attempt.status = 'failed' AND attempt.error LIKE '%SIGKILL%'"),
              "1");
    if (stage == "impact") {  // the surface ran on 8 of 9 impacts: recorded as partial, so is the dispersion
      EXPECT_EQ(sql(wf, "SELECT count(*) FROM result WHERE inputs IS NOT NULL"), "2");
      const auto surface = sql(wf, "SELECT key FROM task WHERE stage = 'surface'");
      auto show = dpiflow({"show", surface, "-w", wf});
      EXPECT_NE(show.out.find("partial: computed from 8 of 9 inputs"), std::string::npos)
          << show.out << show.err;
      auto plan = dpiflow({"plan", wf});
      EXPECT_NE(plan.out.find("partial result (computed from 8 of 9 inputs"), std::string::npos) << plan.out;
    }

    auto r2 = dpiflow({"run", wf, "-j", "2", "-q"});
    ASSERT_EQ(r2.code, 0) << r2.out << r2.err;
    expect_same_tables(want, final_tables(wf), "after a worker kill in " + stage + " and a resume");
    EXPECT_EQ(sql(wf, "SELECT count(*) FROM result WHERE inputs IS NOT NULL"), "0");
    EXPECT_EQ(sql(wf, "SELECT count(*) FROM attempt WHERE status = 'running'"), "0");
    EXPECT_EQ(sql(wf, "PRAGMA integrity_check"), "ok");
    // Nothing that was complete ran twice; only a partial result and what was computed from it did.
    const std::string twice = stage == "impact" ? "2" : "0";
    EXPECT_EQ(sql(wf,
                  "SELECT count(*) FROM (SELECT key FROM attempt WHERE status = 'ok' GROUP BY key "
                  "HAVING count(*) > 1)"),
              twice);
  }
}

}  // namespace
}  // namespace dpiflow::testing
