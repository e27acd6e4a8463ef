// gc deletes only what no campaign references, directly or as upstream of referenced work.
#include <fstream>

#include "store_fixture.hpp"

namespace dpiflow::store::testing {
namespace {

TEST_F(StoreTest, GcKeepsReferencedWorkAndItsUpstream) {
  auto s = coordinator();
  // up -> mid -> top in campaign "c"; "gone" was in campaign "c" once, then dropped from the workflow.
  auto up = fake_task(1, 1, 0, 1e-4);
  auto mid = fake_task(2, 2, 0, 1e-4, {up.key});
  auto top = fake_task(3, 3, 0, 1e-4, {mid.key});
  auto gone = fake_task(4, 4, 0, 1e-4);
  auto gone_down = fake_task(5, 5, 0, 1e-4, {gone.key});
  s->register_campaign(fake_workflow("c", {up, mid, top, gone, gone_down}));
  std::vector<FinishedTask> batch;
  for (int i = 1; i <= 5; ++i) batch.push_back(finished(fake_key(std::uint64_t(i)), 0, i, 4));
  auto art = fs::path(dir) / "art";
  fs::create_directories(art);
  std::ofstream(art / "f.bin") << "0123456789";
  batch[3].artefact_src = art.string();  // gone has an artefact
  s->ingest(batch);
  auto failed = s->begin_attempt(gone.key, running_info());
  (void)failed;
  // Only `top` stays referenced: `mid` and `up` are needed by it, the rest is garbage.
  s->register_campaign(fake_workflow("c", {top}));
  // An orphan artefact directory, as a crash between move and commit would leave.
  fs::create_directories(fs::path(s->artefact_root()) / "orphan");

  auto dry = s->gc(true);
  EXPECT_EQ(dry.keys.size(), 2u);
  EXPECT_EQ(dry.results, 2);
  EXPECT_EQ(dry.attempts, 3);
  EXPECT_EQ(dry.rows, 2 * (1 + 4));
  EXPECT_EQ(dry.artefacts, 1);
  EXPECT_EQ(dry.orphan_dirs, 1);
  EXPECT_EQ(dry.artefact_bytes, 10u);
  EXPECT_EQ(count("SELECT count(*) FROM task"), 5);  // a dry run changes nothing
  EXPECT_TRUE(fs::exists(fs::path(s->artefact_root()) / gone.key));

  auto rep = s->gc(false);
  EXPECT_EQ(rep.keys, (std::vector<std::string>{gone.key, gone_down.key}));
  EXPECT_EQ(count("SELECT count(*) FROM task"), 3);
  EXPECT_EQ(count("SELECT count(*) FROM result"), 3);
  EXPECT_EQ(count("SELECT count(*) FROM fake_series"), 3 * 4);
  EXPECT_EQ(count("SELECT count(*) FROM attempt"), 3);
  EXPECT_EQ(count("SELECT count(*) FROM artefact"), 0);
  EXPECT_EQ(count("SELECT count(*) FROM task_input"), 2);
  EXPECT_FALSE(fs::exists(fs::path(s->artefact_root()) / gone.key));
  EXPECT_FALSE(fs::exists(fs::path(s->artefact_root()) / "orphan"));
  for (const auto& k : {up.key, mid.key, top.key}) EXPECT_TRUE(s->load(k)) << k;
  EXPECT_EQ(integrity(), "ok");
  EXPECT_TRUE(s->gc(false).keys.empty());
}

TEST_F(StoreTest, GcKeepsTasksSharedWithAnotherCampaign) {
  auto s = coordinator();
  auto shared = fake_task(1, 1, 0, 1e-4);
  s->register_campaign(fake_workflow("a", {shared}));
  s->register_campaign(fake_workflow("b", {shared, fake_task(2, 2, 0, 1e-4)}));
  s->register_campaign(fake_workflow("b", {}));
  auto rep = s->gc(false);
  EXPECT_EQ(rep.keys, (std::vector<std::string>{fake_key(2)}));
  EXPECT_EQ(count("SELECT count(*) FROM task"), 1);
}

}  // namespace
}  // namespace dpiflow::store::testing
