// The files that travel between the coordinator and its workers (docs/running.md, "Spool"):
//   <spool>/<key>.<attempt>.input.json    the input document (StageInput + name/labels + where to write)
//   <spool>/<key>.<attempt>.result.json   what the worker returns, written atomically (tmp, fsync, rename)
//   <spool>/<key>.<attempt>.stderr        the attempt's stdout+stderr (its tail is recorded on failure)
//   <spool>/<key>.<attempt>.d/work        scratch directory of the attempt
//   <spool>/<key>.<attempt>.d/artefacts   files kept with the result (moved into the store on ingest)
//   <spool>/<key>.<attempt>.d/rows/<table>.rows  rows the stage streamed (engine/core/row_file.hpp); the
//                                         result file names them instead of holding the rows
#pragma once
#include <cstdint>
#include <optional>
#include <string>

#include "engine/core/json.hpp"
#include "engine/core/stage.hpp"

namespace dpiflow::run {

struct SpoolPaths {
  std::string input, result, stderr_file, dir, work_dir, artefact_dir, rows_dir;
};
SpoolPaths spool_paths(const std::string& spool, const std::string& key, std::int64_t attempt);
// Create the attempt's work and artefact directories (and the spool itself).
void make_attempt_dirs(const SpoolPaths& p);

// StageInput <-> JSON (the input document; upstream tables as {columns, data}). The rvalue forms move the
// typed rows (most of a document's size) instead of copying them.
Json input_to_json(const StageInput& in, const std::string& name, const Json& labels);
Json input_to_json(StageInput&& in, const std::string& name, const Json& labels);
StageInput input_from_json(const Json& doc);
StageInput input_from_json(Json&& doc);
Json output_to_json(const StageOutput& out);
Json output_to_json(StageOutput&& out);
StageOutput output_from_json(const Json& doc);
StageOutput output_from_json(Json&& doc);
// All numbers in the result and the typed rows finite?
bool output_finite(const StageOutput& out);

// What a worker writes for one attempt.
struct ResultFile {
  std::string key;
  std::int64_t attempt = 0;
  bool ok = false;
  std::string error;      // when !ok
  bool retryable = true;  // when !ok
  StageOutput output;     // when ok
  double cpu_s = 0, peak_rss_mb = 0, wall_s = 0;
};
Json result_to_json(const ResultFile& r);
Json result_to_json(ResultFile&& r);
// Parse and validate a result file; nullopt (with *why) if missing, truncated, not ours or not finite, or
// if a row file it names is missing, cut short or damaged (read through once, in bounded memory).
std::optional<ResultFile> read_result_file(const std::string& path, const std::string& key,
                                           std::int64_t attempt, std::string* why = nullptr);

// Write `text` to `path` atomically: `path`.tmp, rename (with `durable`: fsync the file before the rename and
// the directory after it). A reader sees the whole file or none, also when the writer is killed mid-write;
// only a crash of the machine can lose a file written without `durable` (or leave it empty: readers
// validate). Throws std::runtime_error on failure.
void write_file_atomic(const std::string& path, const std::string& text, bool durable = true);
std::string read_file(const std::string& path);  // throws std::runtime_error naming the file
// The last `max_bytes` of a file (a task's stderr), starting at a line boundary; "" if none.
std::string file_tail(const std::string& path, std::size_t max_bytes = 2000);

}  // namespace dpiflow::run
