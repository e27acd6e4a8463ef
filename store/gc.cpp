// Store::gc: remove the work no campaign references, directly or as an upstream of referenced work.
#include <algorithm>
#include <filesystem>
#include <set>

#include "store/store_impl.hpp"

namespace fs = std::filesystem;

namespace dpiflow::store {
namespace {

std::uint64_t dir_bytes(const fs::path& p) {
  std::uint64_t n = 0;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(p, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec))
    if (it->is_regular_file(ec)) n += it->file_size(ec);
  return n;
}

}  // namespace

GcReport Store::gc(bool dry_run) {
  impl_->require_coordinator("gc");
  auto& db = *impl_->db;
  GcReport rep;
  std::vector<std::string> artefact_paths;
  sql::Transaction txn(db);
  {
    auto q = db.use(R"sql(
WITH RECURSIVE keep(key) AS (
  SELECT key FROM campaign_task
  UNION SELECT task_input.upstream_key FROM task_input JOIN keep ON task_input.key = keep.key)
SELECT key FROM task WHERE key NOT IN (SELECT key FROM keep) ORDER BY rowid)sql");
    while (q->step()) rep.keys.push_back(q->text(0));
  }
  db.exec("CREATE TEMP TABLE IF NOT EXISTS gc_key (key TEXT PRIMARY KEY); DELETE FROM temp.gc_key");
  {
    auto ins = db.use("INSERT INTO temp.gc_key(key) VALUES (?)");
    for (const auto& k : rep.keys) {
      ins->bind(1, k);
      ins->run();
      ins->reset();
    }
  }
  rep.results = db.scalar("SELECT count(*) FROM result WHERE key IN (SELECT key FROM temp.gc_key)");
  rep.attempts = db.scalar("SELECT count(*) FROM attempt WHERE key IN (SELECT key FROM temp.gc_key)");
  for (const auto& [name, meta] : impl_->tables)
    rep.rows += db.scalar("SELECT count(*) FROM " + sql::quote_ident(name) +
                          " WHERE \"key\" IN (SELECT key FROM temp.gc_key)");
  {
    auto q = db.use("SELECT path FROM artefact WHERE key IN (SELECT key FROM temp.gc_key)");
    while (q->step()) artefact_paths.push_back(q->text(0));
  }
  rep.artefacts = std::int64_t(artefact_paths.size());
  for (const auto& p : artefact_paths) rep.artefact_bytes += dir_bytes(fs::path(artefact_root()) / p);

  // Typed tables of stages this build does not know have no FOREIGN KEY cascade problem: every typed table
  // references task(key) ON DELETE CASCADE, so one DELETE removes the tasks and everything hanging off them
  // (and the task_input edges among them, checked at the end of the statement).
  if (!dry_run) db.exec("DELETE FROM task WHERE key IN (SELECT key FROM temp.gc_key)");
  db.exec("DELETE FROM temp.gc_key");
  txn.commit();

  // Files after the commit: a crash here leaves orphan directories, which the next gc removes.
  std::set<std::string> live;
  {
    auto q = db.use("SELECT path FROM artefact");
    while (q->step()) live.insert(q->text(0));
  }
  std::error_code ec;
  std::vector<fs::path> remove;
  for (auto it = fs::directory_iterator(artefact_root(), ec); !ec && it != fs::directory_iterator();
       it.increment(ec)) {
    const auto name = it->path().filename().string();
    if (live.count(name)) continue;  // in a dry run this includes the gc keys' own artefacts
    if (std::find(artefact_paths.begin(), artefact_paths.end(), name) == artefact_paths.end()) {
      ++rep.orphan_dirs;
      rep.artefact_bytes += dir_bytes(it->path());
    }
    remove.push_back(it->path());
  }
  if (!dry_run)
    for (const auto& p : remove) fs::remove_all(p, ec);
  return rep;
}

}  // namespace dpiflow::store
