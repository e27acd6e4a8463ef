// Streamed rows: the row file format (complete, cut short, damaged), and a stage's rows through the worker
// pool: written to the attempt's spool directory as the stage produces them, referenced by the result file,
// and refused by the coordinator when the file is not complete.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "engine/core/row_file.hpp"
#include "engine/run/documents.hpp"
#include "engine/run/local_executor.hpp"
#include "engine/run/worker.hpp"
#include "run_test_util.hpp"

namespace dpiflow::testing {
namespace {
namespace fs = std::filesystem;

const std::vector<std::string> kCols = {"i", "x", "name", "maybe"};

std::string write_rows(const std::string& path, int n) {
  RowFileWriter w(path, "t", kCols);
  for (int i = 0; i < n; ++i)
    w.append({i, 0.25 * i, (i % 3) ? "a" : "a longer text", i % 2 ? Cell(nullptr) : Cell(std::int64_t(-i))});
  w.close();
  return path;
}

void flip_byte(const std::string& path, std::uintmax_t at) {
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  f.seekg(std::streamoff(at));
  char c = 0;
  f.read(&c, 1);
  c = char(c ^ 0x01);
  f.seekp(std::streamoff(at));
  f.write(&c, 1);
}

TEST(RowFile, RoundTripsEveryKindOfCell) {
  ScratchDir d;
  const int n = 100000;  // several read chunks
  const auto path = write_rows(d.path + "/t.rows", n);
  RowFileReader r(path);
  EXPECT_EQ(r.columns(), kCols);
  EXPECT_EQ(r.declared_rows(), n);
  std::vector<Cell> row;
  int i = 0;
  while (r.next(row)) {
    ASSERT_EQ(row.size(), 4u);
    ASSERT_EQ(row[0].kind, Cell::Kind::Integer);
    EXPECT_EQ(row[0].i, i);
    ASSERT_EQ(row[1].kind, Cell::Kind::Real);
    EXPECT_EQ(row[1].d, 0.25 * i);
    ASSERT_EQ(row[2].kind, Cell::Kind::Text);
    EXPECT_EQ(row[2].s, (i % 3) ? "a" : "a longer text");
    if (i % 2) {
      EXPECT_EQ(row[3].kind, Cell::Kind::Null);
    } else {
      ASSERT_EQ(row[3].kind, Cell::Kind::Integer);
      EXPECT_EQ(row[3].i, -i);
    }
    ++i;
  }
  EXPECT_EQ(i, n);
  EXPECT_EQ(verify_row_file(path, kCols, n), "");
  EXPECT_NE(verify_row_file(path, kCols, n + 1), "");
  EXPECT_NE(verify_row_file(path, {"i", "x", "name", "other"}, n), "");
}

TEST(RowFile, CutShortOrDamagedFileIsRefused) {
  ScratchDir d;
  const auto good = write_rows(d.path + "/t.rows", 5000);
  const auto size = fs::file_size(good);
  // Cut at several places: inside the trailer, inside the rows, inside the header.
  for (std::uintmax_t keep : {size - 1, size - 24, size / 2, std::uintmax_t(10)}) {
    const auto p = d.path + "/cut.rows";
    fs::copy_file(good, p, fs::copy_options::overwrite_existing);
    fs::resize_file(p, keep);
    const auto why = verify_row_file(p, kCols, 5000);
    EXPECT_NE(why.find("cut short"), std::string::npos) << keep << ": " << why;
  }
  // A flipped byte anywhere before the trailer: the checksum (or the parse) fails.
  for (std::uintmax_t at : {std::uintmax_t(9), size / 3, size / 2 + 1, size - 25}) {
    const auto p = d.path + "/flip.rows";
    fs::copy_file(good, p, fs::copy_options::overwrite_existing);
    flip_byte(p, at);
    EXPECT_NE(verify_row_file(p, kCols, 5000), "") << "byte " << at;
  }
  // The trailer's count changed: the rows do not match it.
  const auto p = d.path + "/count.rows";
  fs::copy_file(good, p, fs::copy_options::overwrite_existing);
  flip_byte(p, size - 16);
  EXPECT_NE(verify_row_file(p, kCols, 5000), "");
  EXPECT_NE(verify_row_file(d.path + "/missing.rows", kCols, 1), "");
}

TEST(RowFile, WriterRefusesBadRowsAndUnclosedFileHasNoTrailer) {
  ScratchDir d;
  const auto path = d.path + "/t.rows";
  {
    RowFileWriter w(path, "t", kCols);
    w.append({1, 2.0, "x", nullptr});
    EXPECT_THROW(w.append({1, 2.0}), StageError);
    EXPECT_THROW(w.append({1, std::nan(""), "x", nullptr}), StageError);
    EXPECT_EQ(w.rows(), 1);
  }  // not closed: a stage that threw
  EXPECT_NE(verify_row_file(path, kCols, 1).find("cut short"), std::string::npos);
}

TEST(RowFile, DefaultContextKeepsRowsInMemory) {
  StageContext ctx;
  auto& w = ctx.rows("t", kCols);
  w.append({1, 0.5, "x", nullptr});
  w.append({true, 1, std::string("y"), 2.5});
  EXPECT_EQ(&ctx.rows("t", kCols), &w);
  EXPECT_THROW(ctx.rows("t", {"i"}), StageError);
  auto t = ctx.take_rows();
  ASSERT_EQ(t.count("t"), 1u);
  EXPECT_EQ(t["t"].columns, kCols);
  EXPECT_EQ(t["t"].data, Json::parse(R"([[1, 0.5, "x", null], [1, 1, "y", 2.5]])"));
  EXPECT_TRUE(ctx.take_rows().empty());
}

// ---- through a worker -------------------------------------------------------------------------------------
run::Job rows_job(const std::string& spool, const std::string& key, std::int64_t attempt, Json params) {
  run::Job j;
  j.key = key;
  j.attempt = attempt;
  j.spec = stages().find("rows");
  j.name = "t";
  j.labels = Json::object();
  j.input.stage = "rows";
  j.input.key = key;
  j.input.params = std::move(params);
  auto p = run::spool_paths(spool, key, attempt);
  run::make_attempt_dirs(p);
  j.input.work_dir = p.work_dir;
  j.input.artefact_dir = p.artefact_dir;
  return j;
}

std::vector<run::Event> run_jobs(const ScratchDir& d, std::vector<run::Job> jobs) {
  run::LocalExecutorOptions o;
  o.slots = 2;
  o.spool = d.path;
  o.exe = DPIFLOW_BIN;
  run::LocalExecutor ex(o);
  const auto n = jobs.size();
  ex.submit(std::move(jobs));
  std::vector<run::Event> out;
  for (int i = 0; i < 2000 && out.size() < n; ++i)
    for (auto& e : ex.poll(0.05)) out.push_back(std::move(e));
  return out;
}

TEST(RowStream, WorkerStreamsRowsToTheSpoolAndTheResultNamesTheFile) {
  ScratchDir d;
  auto ev = run_jobs(d, {rows_job(d.path, "k1", 1, {{"rows", 30000}, {"seed", 2}})});
  ASSERT_EQ(ev.size(), 1u);
  ASSERT_EQ(ev[0].kind, run::EventKind::Finished) << ev[0].error;
  ASSERT_TRUE(ev[0].output);
  const Rows& rows = ev[0].output->tables.at("rows_row");
  EXPECT_TRUE(rows.data.empty());
  EXPECT_EQ(rows.count, 30000);
  EXPECT_EQ(rows.file, run::spool_paths(d.path, "k1", 1).rows_dir + "/rows_row.rows");
  EXPECT_EQ(verify_row_file(rows.file, rows.columns, 30000), "");
  // The result document itself stays small: the rows are in the row file.
  EXPECT_LT(fs::file_size(run::spool_paths(d.path, "k1", 1).result), 4096u);
  EXPECT_GT(fs::file_size(rows.file), 30000u * 100);

  // The same rows as the stage gives in memory (stream: false, inline).
  StageInput in;
  in.stage = "rows";
  in.key = "k2";
  in.params = {{"rows", 30000}, {"seed", 2}, {"stream", false}};
  auto mem = run::run_stage_attempt(*stages().find("rows"), in, 1, false);
  ASSERT_TRUE(mem.ok) << mem.error;
  const auto& data = mem.output.tables.at("rows_row").data;
  ASSERT_EQ(data.size(), 30000u);
  RowFileReader r(rows.file);
  std::vector<Cell> cells;
  std::size_t i = 0;
  while (r.next(cells)) {
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const Json& want = data[i][c];
      switch (cells[c].kind) {
        case Cell::Kind::Integer:
          ASSERT_EQ(Json(cells[c].i), want) << i << "," << c;
          break;
        case Cell::Kind::Real:
          ASSERT_EQ(Json(cells[c].d), want) << i << "," << c;
          break;
        case Cell::Kind::Text:
          ASSERT_EQ(Json(std::string(cells[c].s)), want) << i << "," << c;
          break;
        case Cell::Kind::Null:
          ASSERT_TRUE(want.is_null());
          break;
      }
    }
    ++i;
  }
  EXPECT_EQ(i, 30000u);
  EXPECT_EQ(mem.output.result, ev[0].output->result);
}

TEST(RowStream, ResultWhoseRowFileIsCutShortOrDamagedIsRefused) {
  ScratchDir d;
  auto ev = run_jobs(d, {rows_job(d.path, "k1", 1, {{"rows", 20000}})});
  ASSERT_EQ(ev.size(), 1u);
  ASSERT_EQ(ev[0].kind, run::EventKind::Finished) << ev[0].error;
  const auto p = run::spool_paths(d.path, "k1", 1);
  const std::string file = ev[0].output->tables.at("rows_row").file;
  std::string why;
  ASSERT_TRUE(run::read_result_file(p.result, "k1", 1, &why)) << why;
  const std::string saved = d.path + "/saved.rows";
  fs::copy_file(file, saved);
  // cut short (as a machine crash after the result file was renamed could leave it)
  fs::resize_file(file, fs::file_size(file) / 2);
  EXPECT_FALSE(run::read_result_file(p.result, "k1", 1, &why));
  EXPECT_NE(why.find("cut short"), std::string::npos) << why;
  // one flipped byte
  fs::copy_file(saved, file, fs::copy_options::overwrite_existing);
  flip_byte(file, fs::file_size(file) / 2);
  EXPECT_FALSE(run::read_result_file(p.result, "k1", 1, &why));
  EXPECT_NE(why.find("rows_row"), std::string::npos) << why;
  // missing
  fs::remove(file);
  EXPECT_FALSE(run::read_result_file(p.result, "k1", 1, &why));
  fs::copy_file(saved, file);
  EXPECT_TRUE(run::read_result_file(p.result, "k1", 1, &why)) << why;
}

TEST(RowStream, StageThatFailsMidStreamFailsTheAttemptAndUndeclaredTableIsRefused) {
  ScratchDir d;
  auto ev = run_jobs(d, {rows_job(d.path, "k1", 1, {{"rows", 20000}, {"fail_after", 7000}})});
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].kind, run::EventKind::Failed);
  EXPECT_FALSE(ev[0].retryable);
  EXPECT_NE(ev[0].error.find("after 7000 rows"), std::string::npos) << ev[0].error;
  EXPECT_FALSE(ev[0].output);

  StageSpec s;
  s.name = "sneaky";
  s.run = [](const StageInput&, StageContext& ctx) {
    ctx.rows("not_declared", {"a"}).append({1});
    return StageOutput{};
  };
  StageInput in;
  in.stage = "sneaky";
  auto r = run::run_stage_attempt(s, in, 1, false);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("does not declare"), std::string::npos) << r.error;
}

}  // namespace
}  // namespace dpiflow::testing
