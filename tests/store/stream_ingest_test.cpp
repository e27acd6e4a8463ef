// Streamed rows: a task whose rows come as a row file (StageContext::rows in a worker) is ingested from the
// file in chunks with the same validation as returned rows; a file cut short or damaged is refused with
// nothing written.
#include <filesystem>
#include <fstream>

#include "engine/core/row_file.hpp"
#include "store_fixture.hpp"

namespace dpiflow::store::testing {
namespace {

class StreamIngestTest : public StoreTest {
 protected:
  void SetUp() override {
    StoreTest::SetUp();
    store = coordinator();
    std::vector<TaskSpec> tasks;
    for (int i = 0; i < 3; ++i) tasks.push_back(fake_task(i, 5.0 * (i + 1), 0.25 * i, 1e-4));
    store->register_campaign(fake_workflow("c", tasks));
  }
  // fake_series rows (t_s, v) = (0.1 k, score k) for k < n, streamed into a row file.
  FinishedTask streamed(const std::string& key, double score, int n, const std::string& name) {
    auto f = finished(key, 0, score, 0);
    const std::string file = dir + "/" + name + ".rows";
    RowFileWriter w(file, "fake_series", {"t_s", "v"});
    for (int k = 0; k < n; ++k) w.append({0.1 * k, score * k});
    w.close();
    Rows r;
    r.columns = {"t_s", "v"};
    r.file = file;
    r.count = n;
    f.output.tables["fake_series"] = r;
    return f;
  }
  std::int64_t rows() { return count("SELECT count(*) FROM fake_series"); }
  void expect_refused(std::vector<FinishedTask> batch, const std::string& needle) {
    const auto before = rows();
    const auto results = count("SELECT count(*) FROM result");
    try {
      store->ingest(batch);
      ADD_FAILURE() << "ingest accepted a batch with " << needle;
    } catch (const StoreError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
    EXPECT_EQ(rows(), before);
    EXPECT_EQ(count("SELECT count(*) FROM result"), results);
  }
  std::unique_ptr<Store> store;
};

TEST_F(StreamIngestTest, RowsComeFromTheFileInOrder) {
  // More rows than one read chunk of the file (1 MiB): ~ 19 bytes a row.
  const int n = 120000;
  std::vector<FinishedTask> batch{streamed(fake_key(0), 0.5, n, "a"), finished(fake_key(1), 0, 2.0, 3)};
  store->ingest(batch);
  EXPECT_EQ(count("SELECT count(*) FROM fake_series WHERE key = '" + fake_key(0) + "'"), n);
  EXPECT_EQ(count("SELECT count(*) FROM fake_series WHERE key = '" + fake_key(1) + "'"), 3);
  // row numbers 0..n-1 and the values of each row
  EXPECT_EQ(count("SELECT count(*) FROM fake_series WHERE key = '" + fake_key(0) +
                  "' AND abs(v - 0.5 * row) < 1e-9 AND abs(t_s - 0.1 * row) < 1e-9"),
            n);
  EXPECT_EQ(count("SELECT max(row) FROM fake_series WHERE key = '" + fake_key(0) + "'"), n - 1);
  EXPECT_EQ(integrity(), "ok");
}

TEST_F(StreamIngestTest, TruncatedFileIsRefusedWithNothingWritten) {
  auto a = finished(fake_key(0), 0, 1.0, 2);
  auto b = streamed(fake_key(1), 2.0, 5000, "b");
  const auto file = b.output.tables["fake_series"].file;
  std::filesystem::resize_file(file, std::filesystem::file_size(file) - 40);
  expect_refused({a, b}, "cut short");
}

TEST_F(StreamIngestTest, FlippedByteIsRefused) {
  auto a = finished(fake_key(0), 0, 1.0, 2);
  auto b = streamed(fake_key(1), 2.0, 5000, "b");
  const auto file = b.output.tables["fake_series"].file;
  {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(std::streamoff(std::filesystem::file_size(file) / 2));
    char c = 0;
    f.read(&c, 1);
    f.seekp(std::streamoff(std::filesystem::file_size(file) / 2));
    c = char(c ^ 0x10);
    f.write(&c, 1);
  }
  expect_refused({a, b}, "row file");
}

TEST_F(StreamIngestTest, CountOrColumnsOtherThanTheResultSaysAreRefused) {
  auto a = streamed(fake_key(1), 2.0, 10, "b");
  a.output.tables["fake_series"].count = 11;
  expect_refused({a}, "the result says");
  auto b = streamed(fake_key(1), 2.0, 10, "c");
  b.output.tables["fake_series"].columns = {"v", "t_s"};
  expect_refused({b}, "other columns");
}

TEST_F(StreamIngestTest, MistypedStreamedCellIsRefused) {
  auto f = finished(fake_key(0), 0, 1.0, 0);
  const std::string file = dir + "/typed.rows";
  RowFileWriter w(file, "fake_result", {"score", "n", "label"});
  w.append({1.5, 3, "ok"});
  w.append({2.5, 2.5, "fraction in an integer column"});
  w.close();
  Rows r;
  r.columns = {"score", "n", "label"};
  r.file = file;
  r.count = 2;
  f.output.tables["fake_result"] = r;
  expect_refused({f}, "row 1, column 'n': expected an integer");
  auto g = finished(fake_key(0), 0, 1.0, 0);
  const std::string file2 = dir + "/typed2.rows";
  RowFileWriter w2(file2, "fake_result", {"score", "n", "label"});
  w2.append({"text", 3, "in a real column"});
  w2.close();
  r.file = file2;
  r.count = 1;
  g.output.tables["fake_result"] = r;
  expect_refused({g}, "expected a number");
}

}  // namespace
}  // namespace dpiflow::store::testing
