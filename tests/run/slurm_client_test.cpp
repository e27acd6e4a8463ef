// The Slurm executor's parsing of Slurm's output and the store placement check, without a cluster (the
// cluster tests are in slow_slurm_cluster.cpp).
#include <gtest/gtest.h>

#include "../cli/cli_util.hpp"
#include "engine/run/network_fs.hpp"
#include "engine/run/slurm_client.hpp"
#include "engine/run/slurm_executor.hpp"

namespace dpiflow::run {
namespace {

TEST(SlurmClient, SplitsArrayElementIds) {
  auto e = split_element_id("4711_3");
  ASSERT_TRUE(e);
  EXPECT_EQ(e->first, "4711");
  EXPECT_EQ(e->second, "3");
  for (const char* bad : {"4711", "_3", "4711_", "47a1_3", "4711_3_1", "", "pid 12"})
    EXPECT_FALSE(split_element_id(bad)) << bad;
}

TEST(SlurmClient, ParsesAnScontrolRecord) {
  const auto kv = parse_scontrol_line(
      "JobId=4714 ArrayJobId=4711 ArrayTaskId=3 JobName=dpiflow-12 JobState=OUT_OF_MEMORY "
      "Reason=OutOfMemory Dependency=(null) ExitCode=0:125 RunTime=00:00:02\n");
  EXPECT_EQ(kv.at("ArrayJobId"), "4711");
  EXPECT_EQ(kv.at("ArrayTaskId"), "3");
  EXPECT_EQ(kv.at("JobState"), "OUT_OF_MEMORY");
  EXPECT_EQ(kv.at("ExitCode"), "0:125");
  EXPECT_EQ(kv.at("Dependency"), "(null)");
  EXPECT_EQ(kv.count("RunTimeX"), 0u);
}

TEST(SlurmEnd, ClassifiesWhyAnElementEndedWithoutAResult) {
  auto v = classify_end({"TIMEOUT", "0:15", "TimeLimit"});
  EXPECT_EQ(v.kind, EventKind::Timeout);
  EXPECT_TRUE(v.timeout);
  EXPECT_FALSE(v.out_of_memory);
  EXPECT_NE(v.what.find("time limit"), std::string::npos) << v.what;
  EXPECT_NE(v.what.find("signal 15"), std::string::npos) << v.what;

  v = classify_end({"OUT_OF_MEMORY", "0:125", "OutOfMemory"});
  EXPECT_EQ(v.kind, EventKind::Crashed);
  EXPECT_TRUE(v.out_of_memory);
  EXPECT_NE(v.what.find("out of memory"), std::string::npos) << v.what;

  v = classify_end({"FAILED", "137:0", "NonZeroExitCode"});
  EXPECT_EQ(v.kind, EventKind::Crashed);
  EXPECT_FALSE(v.timeout || v.out_of_memory);
  EXPECT_NE(v.what.find("exit code 137 (SIGKILL"), std::string::npos) << v.what;

  v = classify_end({"NODE_FAIL", "", "None"});
  EXPECT_NE(v.what.find("node failed"), std::string::npos) << v.what;
  EXPECT_EQ(v.what.find("reason"), std::string::npos) << v.what;

  v = classify_end({"CANCELLED by 0", "0:0", ""});
  EXPECT_NE(v.what.find("cancelled outside dpiflow"), std::string::npos) << v.what;
  EXPECT_EQ(v.kind, EventKind::Crashed) << "not Cancelled: the run would take it for its own interrupt";

  v = classify_end({});
  EXPECT_NE(v.what.find("unknown"), std::string::npos) << v.what;
}

TEST(NetworkFs, NamesNetworkFileSystemsOnly) {
  EXPECT_EQ(network_fs_name(0x6969).value_or(""), "nfs");
  EXPECT_EQ(network_fs_name(long(0xFF534D42UL)).value_or(""), "cifs");
  EXPECT_EQ(network_fs_name(0x0BD00BD0).value_or(""), "lustre");
  EXPECT_FALSE(network_fs_name(0xEF53));      // ext4
  EXPECT_FALSE(network_fs_name(0x58465342));  // xfs
  EXPECT_FALSE(network_fs_name(0x01021994));  // tmpfs
  EXPECT_FALSE(network_file_system("/tmp/some/store/not/yet/made.sqlite"));
}

TEST(SlurmExecutor, ARunForSlurmWithoutSlurmExits5AndCreatesNothing) {
  testing::ScratchDir d;
  const auto wf =
      d.file("wf.yaml", "campaign: c\nstore: c.sqlite\ntasks:\n  a:\n    stage: noop\n    executor: slurm\n");
  const char* path = std::getenv("PATH");
  const std::string saved = path ? path : "";
  ::setenv("PATH", (d.path + "/no-slurm-here").c_str(), 1);  // the child finds no sbatch
  auto r = testing::dpiflow({"run", wf});
  ::setenv("PATH", saved.c_str(), 1);
  EXPECT_EQ(r.code, 5) << r.out << r.err;
  EXPECT_NE(r.err.find("go to Slurm, but the Slurm client programs"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(d.path + "/c.sqlite"));
  EXPECT_FALSE(std::filesystem::exists(d.path + "/c.sqlite.lock"));
}

}  // namespace
}  // namespace dpiflow::run
