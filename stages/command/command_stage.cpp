#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

#include "engine/core/param_spec.hpp"
#include "engine/core/sha256.hpp"
#include "stages/command/program.hpp"
#include "stages/command/register.hpp"

namespace dpiflow {
namespace {
using namespace command_stage;

std::vector<std::string> command_of(const Json& params) {
  if (!params.contains("command") || !params["command"].is_array()) return {};
  std::vector<std::string> argv;
  for (const auto& a : params["command"]) argv.push_back(a.is_string() ? a.get<std::string>() : a.dump());
  return argv;
}

std::string slurp(const std::string& path, bool* ok) {
  std::ifstream in(path, std::ios::binary);
  *ok = bool(in);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The document on the program's stdin: the task's stage input (as the engine's worker document,
// docs/running.md).
Json input_document(const StageInput& in) {
  Json up = Json::array();
  for (const auto& u : in.upstream) {
    Json tables = Json::object();
    for (const auto& [name, rows] : u.tables)
      tables[name] = Json{{"columns", rows.columns}, {"data", rows.data}};
    up.push_back(Json{{"name", u.name},
                      {"stage", u.stage},
                      {"key", u.key},
                      {"params", u.params},
                      {"labels", u.labels},
                      {"result", u.result},
                      {"tables", std::move(tables)},
                      {"artefact_dir", u.artefact_dir}});
  }
  return Json{{"stage", in.stage},         {"key", in.key},           {"params", in.params},
              {"upstream", std::move(up)}, {"work_dir", in.work_dir}, {"artefact_dir", in.artefact_dir}};
}

// The sha256 of a program file, or "" if it cannot be read. Remembered per file identity (device, inode,
// size, modification and change times): expanding 3,000 tasks of one program reads and hashes it once,
// and an edited file has a new identity, so it is hashed again.
std::string program_hash(const std::string& prog) {
  struct stat sb {};
  if (::stat(prog.c_str(), &sb) != 0) return "";
  const std::string id = prog + '\0' + std::to_string(sb.st_dev) + ':' + std::to_string(sb.st_ino) + ':' +
                         std::to_string(sb.st_size) + ':' + std::to_string(sb.st_mtim.tv_sec) + '.' +
                         std::to_string(sb.st_mtim.tv_nsec) + ':' + std::to_string(sb.st_ctim.tv_sec) + '.' +
                         std::to_string(sb.st_ctim.tv_nsec);
  static std::mutex mu;
  static std::map<std::string, std::string> known;
  std::lock_guard<std::mutex> lock(mu);
  if (auto it = known.find(id); it != known.end()) return it->second;
  bool ok = false;
  std::string bytes = slurp(prog, &ok);
  if (!ok) return "";
  return known[id] = sha256_hex(bytes);
}

std::string trim(const std::string& s) {
  auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

StageOutput run_command(const StageInput& in, StageContext&) {
  auto argv = command_of(in.params);
  if (argv.empty())
    throw StageError("command stage: params.command must be a non-empty list [program, arg...]");
  std::string err;
  std::string prog = resolve_program(argv[0], &err);
  if (prog.empty()) throw StageError("command stage: " + err);
  // The program runs in its work directory: a relative path must be made absolute first (it is relative to
  // the directory dpiflow was started in, as for version_suffix).
  argv[0] = std::filesystem::absolute(prog).string();
  ProgramRun r = run_program(argv, in.work_dir, input_document(in).dump());
  if (r.wait_status != 0)
    throw std::runtime_error("command '" + prog + "' failed: " + describe_status(r.wait_status));
  std::string text = trim(r.out);
  std::string from = "its stdout";
  if (text.empty() && !in.work_dir.empty()) {
    bool ok = false;
    text = trim(slurp(in.work_dir + "/result.json", &ok));
    from = "result.json";
    if (!ok) text.clear();
  }
  if (text.empty())
    throw StageError("command '" + prog + "' printed nothing on stdout and wrote no result.json");
  Json result;
  try {
    result = Json::parse(text);
  } catch (const std::exception& e) {
    throw StageError("command '" + prog + "': " + from + " is not one JSON object (" + e.what() +
                     "); it starts with: " + text.substr(0, 200));
  }
  if (!result.is_object())
    throw StageError("command '" + prog + "': " + from +
                     " is JSON but not an object: " + text.substr(0, 200));
  StageOutput out;
  out.result = std::move(result);
  return out;
}

}  // namespace

void register_command_stages(StageRegistry& registry) {
  StageSpec s;
  s.name = "command";
  s.version = "1";
  s.doc = "Run an external program: input document as JSON on stdin, one JSON object (the result) on stdout";
  s.open_params = true;
  s.params.push_back(param::text_list(
      "command", nullptr, {},
      "[program, arg, ...]; the program is looked up on PATH; its content hash is part of the "
      "version"));
  s.check = [](const Json& params, std::vector<Diagnostic>& problems) {
    auto argv = command_of(params);
    if (argv.empty()) {
      problems.push_back(Diagnostic{"", 0, 0, "command", "must be a non-empty list [program, arg, ...]"});
      return;
    }
    std::string err;
    std::string prog = resolve_program(argv[0], &err);
    if (prog.empty() || program_hash(prog).empty())
      problems.push_back(
          Diagnostic{"", 0, 0, "command[0]", err.empty() ? "cannot read program " + prog : err});
  };
  s.version_suffix = [](const Json& params) -> std::string {
    auto argv = command_of(params);
    if (argv.empty()) throw std::invalid_argument("command stage: params.command is empty");
    std::string err;
    std::string prog = resolve_program(argv[0], &err);
    if (prog.empty()) throw std::invalid_argument("command stage: " + err);
    std::string hash = program_hash(prog);
    if (hash.empty()) throw std::invalid_argument("command stage: cannot read program " + prog);
    return hash;
  };
  s.run = run_command;
  registry.add(std::move(s));
}

}  // namespace dpiflow
