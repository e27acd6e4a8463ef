#include "engine/run/documents.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "engine/core/row_file.hpp"

namespace dpiflow::run {
namespace fs = std::filesystem;

SpoolPaths spool_paths(const std::string& spool, const std::string& key, std::int64_t attempt) {
  const std::string base = spool + "/" + key + "." + std::to_string(attempt);
  SpoolPaths p;
  p.input = base + ".input.json";
  p.result = base + ".result.json";
  p.stderr_file = base + ".stderr";
  p.dir = base + ".d";
  p.work_dir = p.dir + "/work";
  p.artefact_dir = p.dir + "/artefacts";
  p.rows_dir = p.dir + "/rows";
  return p;
}

// Three mkdir calls in the usual case (the spool exists, the attempt is new); create_directories, with its
// stat of every component and its errors, when one fails.
void make_attempt_dirs(const SpoolPaths& p) {
  for (const std::string* d : {&p.dir, &p.work_dir, &p.artefact_dir})
    if (::mkdir(d->c_str(), 0777) != 0) fs::create_directories(*d);
}

// Typed rows are most of a document's size (a stage II run logs millions of collision rows), so the
// functions that take a document or rows by rvalue move the rows instead of copying them: one copy of the
// rows in memory instead of two or three (docs/running.md, "Limits").
static Json rows_to_json(std::map<std::string, Rows>&& tables) {
  Json t = Json::object();
  for (auto& [name, rows] : tables) {
    Json& e = t[name];
    e["columns"] = std::move(rows.columns);
    if (!rows.file.empty()) {  // streamed: a reference to the row file
      e["file"] = std::move(rows.file);
      e["rows"] = rows.count;
    } else {
      e["data"] = std::move(rows.data);
    }
  }
  tables.clear();
  return t;
}

static std::map<std::string, Rows> rows_from_json(Json&& t) {
  std::map<std::string, Rows> out;
  if (!t.is_object()) return out;
  for (auto& [name, v] : t.items()) {
    Rows r;
    r.columns = v.at("columns").get<std::vector<std::string>>();
    if (v.contains("file")) {
      r.file = v.at("file").get<std::string>();
      r.count = v.at("rows").get<std::int64_t>();
      if (r.file.empty()) throw std::runtime_error("table " + name + ": empty row file name");
    } else {
      r.data = std::move(v.at("data"));
    }
    out.emplace(name, std::move(r));
  }
  return out;
}

// The member `k` of an object, moved out, or `fallback` if absent.
static Json take(Json& doc, const char* k, Json fallback) {
  auto it = doc.find(k);
  return it == doc.end() ? std::move(fallback) : std::move(*it);
}

Json input_to_json(StageInput&& in, const std::string& name, const Json& labels) {
  Json up = Json::array();
  for (auto& u : in.upstream) {
    Json e = Json::object();
    e["name"] = u.name;
    e["stage"] = u.stage;
    e["key"] = u.key;
    e["params"] = std::move(u.params);
    e["labels"] = std::move(u.labels);
    e["result"] = std::move(u.result);
    e["tables"] = rows_to_json(std::move(u.tables));
    e["artefact_dir"] = u.artefact_dir;
    up.push_back(std::move(e));
  }
  in.upstream.clear();
  Json doc = Json::object();
  doc["stage"] = in.stage;
  doc["key"] = in.key;
  doc["name"] = name;
  doc["labels"] = labels;
  doc["params"] = std::move(in.params);
  doc["upstream"] = std::move(up);
  doc["work_dir"] = in.work_dir;
  doc["artefact_dir"] = in.artefact_dir;
  return doc;
}

StageInput input_from_json(Json&& doc) {
  StageInput in;
  in.stage = doc.at("stage").get<std::string>();
  in.key = doc.at("key").get<std::string>();
  in.params = std::move(doc.at("params"));
  in.work_dir = doc.value("work_dir", "");
  in.artefact_dir = doc.value("artefact_dir", "");
  for (auto& u : doc.at("upstream")) {
    UpstreamInput x;
    x.name = u.value("name", "");
    x.stage = u.value("stage", "");
    x.key = u.value("key", "");
    x.params = take(u, "params", Json::object());
    x.labels = take(u, "labels", Json::object());
    x.result = take(u, "result", Json::object());
    x.tables = rows_from_json(take(u, "tables", Json::object()));
    x.artefact_dir = u.value("artefact_dir", "");
    in.upstream.push_back(std::move(x));
  }
  return in;
}

// The copying forms: a copy, then the moving form (one way to write each document).
Json input_to_json(const StageInput& in, const std::string& name, const Json& labels) {
  return input_to_json(StageInput(in), name, labels);
}

StageInput input_from_json(const Json& doc) {
  return input_from_json(Json(doc));
}

Json output_to_json(const StageOutput& out) {
  return output_to_json(StageOutput(out));
}

StageOutput output_from_json(Json&& doc) {
  StageOutput out;
  out.result = std::move(doc.at("result"));
  out.tables = rows_from_json(take(doc, "tables", Json::object()));
  out.warnings = doc.value("warnings", std::vector<std::string>{});
  return out;
}

StageOutput output_from_json(const Json& doc) {
  return output_from_json(Json(doc));
}

bool output_finite(const StageOutput& out) {
  if (!all_finite(out.result)) return false;
  for (const auto& [name, rows] : out.tables)
    if (!all_finite(rows.data)) return false;
  return true;
}

Json output_to_json(StageOutput&& out) {
  Json j = Json::object();
  j["result"] = std::move(out.result);
  j["tables"] = rows_to_json(std::move(out.tables));
  j["warnings"] = std::move(out.warnings);
  return j;
}

Json result_to_json(ResultFile&& r) {
  Json j{{"key", r.key},     {"attempt", r.attempt},         {"status", r.ok ? "ok" : "failed"},
         {"cpu_s", r.cpu_s}, {"peak_rss_mb", r.peak_rss_mb}, {"wall_s", r.wall_s}};
  if (r.ok) {
    j["output"] = output_to_json(std::move(r.output));
  } else {
    j["error"] = r.error;
    j["retryable"] = r.retryable;
  }
  return j;
}

Json result_to_json(const ResultFile& r) {
  return result_to_json(ResultFile(r));
}

std::optional<ResultFile> read_result_file(const std::string& path, const std::string& key,
                                           std::int64_t attempt, std::string* why) {
  auto fail = [&](const std::string& w) -> std::optional<ResultFile> {
    if (why) *why = w;
    return std::nullopt;
  };
  std::error_code ec;
  if (!fs::exists(path, ec)) return fail("no result file " + path);
  Json j;
  try {
    j = Json::parse(read_file(path));
  } catch (const std::exception& e) {
    return fail("unreadable result file " + path + ": " + e.what());
  }
  try {
    ResultFile r;
    r.key = j.at("key").get<std::string>();
    r.attempt = j.at("attempt").get<std::int64_t>();
    if (r.key != key || r.attempt != attempt)
      return fail("result file " + path + " belongs to " + r.key + " attempt " + std::to_string(r.attempt));
    r.ok = j.at("status").get<std::string>() == "ok";
    r.cpu_s = j.value("cpu_s", 0.0);
    r.peak_rss_mb = j.value("peak_rss_mb", 0.0);
    r.wall_s = j.value("wall_s", 0.0);
    if (r.ok) {
      r.output = output_from_json(std::move(j.at("output")));
      // NaN/Inf cannot be written as JSON numbers (they come out as null); the worker checks before writing,
      // this catches a non-number result document.
      if (!r.output.result.is_object()) return fail("result file " + path + ": result is not a JSON object");
      if (!output_finite(r.output)) return fail("result file " + path + ": non-finite number");
      // Streamed rows: each row file complete (its trailer: count and checksum) and the one the result
      // names; a file cut short by a crash, or damaged since, fails the attempt here (retryable).
      for (const auto& [name, rows] : r.output.tables) {
        if (rows.file.empty()) continue;
        auto bad = verify_row_file(rows.file, rows.columns, rows.count);
        if (!bad.empty()) return fail("result file " + path + ", table " + name + ": " + bad);
      }
    } else {
      r.error = j.value("error", "");
      r.retryable = j.value("retryable", true);
    }
    return r;
  } catch (const std::exception& e) {
    return fail("malformed result file " + path + ": " + e.what());
  }
}

static void write_all(int fd, const char* data, std::size_t n, const std::string& what) {
  while (n > 0) {
    ssize_t w = ::write(fd, data, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error("cannot write " + what + ": " + std::strerror(errno));
    }
    data += w;
    n -= std::size_t(w);
  }
}

void write_file_atomic(const std::string& path, const std::string& text, bool durable) {
  const std::string tmp = path + ".tmp";
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot create " + tmp + ": " + std::strerror(errno));
  try {
    // In chunks, so that a kill mid-write (tested) really leaves a partial tmp file behind.
    const std::size_t chunk = 1 << 16;
    for (std::size_t off = 0; off < text.size(); off += chunk)
      write_all(fd, text.data() + off, std::min(chunk, text.size() - off), tmp);
    if (durable && ::fsync(fd) != 0)
      throw std::runtime_error("cannot fsync " + tmp + ": " + std::strerror(errno));
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0)
    throw std::runtime_error("cannot rename " + tmp + ": " + std::strerror(errno));
  if (!durable) return;
  const std::string dir = fs::path(path).parent_path().string();
  int dfd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

// open, read until EOF, close: no stream objects (the worker and the coordinator read two small files per
// task).
std::string read_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error("cannot read " + path + ": " + std::strerror(errno));
  std::string out;
  char buf[16384];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n > 0) {
      out.append(buf, std::size_t(n));
    } else if (n == 0) {
      break;
    } else if (errno != EINTR) {
      const int e = errno;
      ::close(fd);
      throw std::runtime_error("cannot read " + path + ": " + std::strerror(e));
    }
  }
  ::close(fd);
  return out;
}

std::string file_tail(const std::string& path, std::size_t max_bytes) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return "";
  const auto size = static_cast<std::size_t>(in.tellg());
  const std::size_t start = size > max_bytes ? size - max_bytes : 0;
  in.seekg(static_cast<std::streamoff>(start));
  std::string s(size - start, '\0');
  in.read(s.data(), static_cast<std::streamsize>(s.size()));
  if (start > 0) {
    auto nl = s.find('\n');
    if (nl != std::string::npos && nl + 1 < s.size()) s = s.substr(nl + 1);
  }
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

}  // namespace dpiflow::run
