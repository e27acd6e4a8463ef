// Partial results in the store: an attempt's inputs record goes with its result, result_identities and
// partial_results read it back, a rerun replaces it, and a store of schema version 1 migrates with its
// results complete.
#include "store_fixture.hpp"

namespace dpiflow::store::testing {
namespace {

const std::string kPartial = R"({"of":3,"used":["a@1","b@2"]})";

class PartialTest : public StoreTest {
 protected:
  void SetUp() override {
    StoreTest::SetUp();
    store = coordinator();
    store->register_campaign(fake_workflow("c", {fake_task(0, 5, 0, 1e-4), fake_task(1, 10, 0, 1e-4)}));
  }
  void ingest(int i, const std::string& inputs) {
    auto info = running_info();
    info.inputs = inputs;
    auto id = store->begin_attempt(fake_key(i), info);
    std::vector<FinishedTask> batch{finished(fake_key(i), id, 0.5)};
    store->ingest(batch);
  }
  std::unique_ptr<Store> store;
};

TEST_F(PartialTest, TheAttemptsInputsGoWithItsResult) {
  ingest(0, kPartial);
  ingest(1, "");
  auto ids = store->result_identities({fake_key(0), fake_key(1), fake_key(2)});
  ASSERT_EQ(ids.size(), 2u);
  EXPECT_EQ(ids.at(fake_key(0)).inputs, kPartial);
  EXPECT_TRUE(ids.at(fake_key(0)).partial());
  EXPECT_FALSE(ids.at(fake_key(1)).partial());
  EXPECT_EQ(ids.at(fake_key(1)).attempt, count("SELECT id FROM attempt WHERE key = '" + fake_key(1) + "'"));
  auto partial = store->partial_results({fake_key(0), fake_key(1)});
  ASSERT_EQ(partial.size(), 1u);
  EXPECT_EQ(partial.at(fake_key(0)), kPartial);
  EXPECT_TRUE(store->partial_results({fake_key(1)}).empty());
  auto loaded = store->load(fake_key(0));
  ASSERT_TRUE(loaded);
  EXPECT_EQ(loaded->inputs, kPartial);
  // Both sets count as stored results (done_keys), the scheduler tells them apart.
  EXPECT_EQ(store->done_keys({fake_key(0), fake_key(1)}).size(), 2u);
}

TEST_F(PartialTest, ARecomputationReplacesThePartialResult) {
  ingest(0, kPartial);
  ingest(0, "");
  EXPECT_TRUE(store->partial_results({fake_key(0)}).empty());
  EXPECT_EQ(count("SELECT count(*) FROM result WHERE inputs IS NOT NULL"), 0);
  EXPECT_EQ(count("SELECT count(*) FROM attempt WHERE key = '" + fake_key(0) + "' AND inputs IS NOT NULL"),
            1);
}

TEST_F(PartialTest, AnInputsRecordMustBeJson) {
  auto info = running_info();
  info.inputs = "not json";
  EXPECT_THROW(store->begin_attempt(fake_key(0), info), StoreError);
}

TEST_F(PartialTest, AVersionOneStoreMigratesWithCompleteResults) {
  ingest(0, "");
  store.reset();
  {  // back to schema version 1: the columns of step 2 dropped
    sql::Db db(path, SQLITE_OPEN_READWRITE);
    db.exec(
        "ALTER TABLE result DROP COLUMN inputs; ALTER TABLE attempt DROP COLUMN inputs; "
        "PRAGMA user_version = 1");
  }
  store = coordinator();
  EXPECT_EQ(count("PRAGMA user_version"), schema_version());
  EXPECT_EQ(count("SELECT count(*) FROM result WHERE inputs IS NULL"), 1);
  EXPECT_TRUE(store->partial_results({fake_key(0)}).empty());
}

}  // namespace
}  // namespace dpiflow::store::testing
