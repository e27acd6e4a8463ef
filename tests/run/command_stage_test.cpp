// The `command` stage in-process: stdin/stdout protocol, result.json fallback, failures, program hash.
#include <gtest/gtest.h>

#include <csignal>

#include "engine/core/sha256.hpp"
#include "run_test_util.hpp"

namespace dpiflow::testing {
namespace {

class NullCtx : public StageContext {};

StageOutput run_cmd(const Json& params, const std::string& work_dir = "") {
  const StageSpec* s = stages().find("command");
  EXPECT_TRUE(s);
  StageInput in;
  in.stage = "command";
  in.key = "k123";
  in.params = params;
  in.work_dir = work_dir;
  UpstreamInput u;
  u.name = "up";
  u.stage = "noop";
  u.key = "k0";
  u.result = Json{{"sum", 41.0}};
  in.upstream.push_back(u);
  NullCtx ctx;
  return s->run(in, ctx);
}

TEST(CommandStage, Sha256MatchesNistVectors) {
  using dpiflow::sha256_hex;
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256_hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(CommandStage, ProgramReadsInputOnStdinAndPrintsItsResult) {
  ScratchDir d;
  // Uses the params and the upstream result from the input document (python3 is not assumed: jq neither).
  auto script = d.file("add.sh",
                       "#!/bin/sh\n"
                       "doc=$(cat)\n"
                       "case \"$doc\" in *'\"sum\":41.0'*) up=41 ;; *) up=0 ;; esac\n"
                       "case \"$doc\" in *'\"factor\":2'*) f=2 ;; *) f=1 ;; esac\n"
                       "echo \"{\\\"value\\\": $((up * f)), \\\"arg\\\": \\\"$1\\\"}\"\n",
                       true);
  auto out = run_cmd(Json{{"command", {script, "hello"}}, {"factor", 2}});
  EXPECT_EQ(out.result["value"], 82);
  EXPECT_EQ(out.result["arg"], "hello");
}

// The program starts (clone with CLONE_VM | CLONE_VFORK) with no signal blocked and SIGPIPE at its default,
// even though the caller blocks signals around the start and ignores SIGPIPE; an ignored SIGHUP stays
// ignored.
TEST(CommandStage, ProgramStartsWithTheCallersSignalStateButSigpipeDefault) {
  ScratchDir d;
  auto script = d.file("sig.sh",
                       "#!/bin/sh\ncat >/dev/null\n"
                       "s=$(grep -E 'SigBlk|SigIgn' /proc/self/status | tr -d '\\t\\n')\n"
                       "echo \"{\\\"s\\\": \\\"$s\\\"}\"\n",
                       true);
  auto old_hup = ::signal(SIGHUP, SIG_IGN);
  auto old_pipe = ::signal(SIGPIPE, SIG_IGN);
  auto out = run_cmd(Json{{"command", {script}}}, d.path);
  ::signal(SIGHUP, old_hup);
  ::signal(SIGPIPE, old_pipe);
  EXPECT_EQ(out.result["s"], "SigBlk:0000000000000000SigIgn:0000000000000001");
}

TEST(CommandStage, ResultJsonInTheWorkDirectoryIsTheFallback) {
  ScratchDir d;
  auto script =
      d.file("w.sh", "#!/bin/sh\ncat >/dev/null\necho '{\"from\": \"file\"}' > result.json\n", true);
  auto out = run_cmd(Json{{"command", {script}}}, d.path);
  EXPECT_EQ(out.result["from"], "file");
}

TEST(CommandStage, NonZeroExitAndBadOutputFail) {
  ScratchDir d;
  auto fail = d.file("f.sh", "#!/bin/sh\necho oops >&2\nexit 4\n", true);
  try {
    run_cmd(Json{{"command", {fail}}});
    FAIL() << "expected a failure";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("exit status 4"), std::string::npos) << e.what();
  }
  auto junk = d.file("j.sh", "#!/bin/sh\necho not json\n", true);
  EXPECT_THROW(run_cmd(Json{{"command", {junk}}}), StageError);
  auto arr = d.file("a.sh", "#!/bin/sh\necho '[1,2]'\n", true);
  EXPECT_THROW(run_cmd(Json{{"command", {arr}}}), StageError);
  auto none = d.file("n.sh", "#!/bin/sh\ntrue\n", true);
  EXPECT_THROW(run_cmd(Json{{"command", {none}}}, d.path), StageError);
}

TEST(CommandStage, ProgramThatIgnoresStdinDoesNotHang) {
  // A big input document and a program that never reads it.
  ScratchDir d;
  auto script = d.file("q.sh", "#!/bin/sh\necho '{\"ok\": true}'\n", true);
  Json params{{"command", {script}}, {"blob", std::string(4 << 20, 'x')}};
  auto out = run_cmd(params);
  EXPECT_EQ(out.result["ok"], true);
}

TEST(CommandStage, VersionSuffixIsTheProgramHashAndFollowsItsContent) {
  ScratchDir d;
  const StageSpec* s = stages().find("command");
  auto p = d.file("v.sh", "#!/bin/sh\necho '{}'\n", true);
  Json params{{"command", {p}}};
  auto v1 = s->version_suffix(params);
  EXPECT_EQ(v1, dpiflow::sha256_hex("#!/bin/sh\necho '{}'\n"));
  d.file("v.sh", "#!/bin/sh\necho '{\"changed\": 1}'\n", true);
  EXPECT_NE(s->version_suffix(params), v1);
  // Found on PATH: `sh` resolves to a real file.
  EXPECT_EQ(s->version_suffix(Json{{"command", {"sh", "-c", "true"}}}).size(), 64u);
}

TEST(CommandStage, MissingProgramIsAValidationError) {
  const StageSpec* s = stages().find("command");
  std::vector<Diagnostic> problems;
  s->check(Json{{"command", {"no-such-program-dpiflow"}}}, problems);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].path, "command[0]");
  EXPECT_NE(problems[0].message.find("not found on PATH"), std::string::npos);
  problems.clear();
  s->check(Json{{"command", {"/etc/passwd"}}}, problems);  // not executable
  EXPECT_EQ(problems.size(), 1u);
  problems.clear();
  s->check(Json{{"command", Json::array()}}, problems);
  EXPECT_EQ(problems.size(), 1u);
  EXPECT_THROW(s->version_suffix(Json{{"command", {"no-such-program-dpiflow"}}}), std::invalid_argument);
}

}  // namespace
}  // namespace dpiflow::testing
