// The Slurm executor's parsing of Slurm's output and the store placement check, without a cluster (the
// cluster tests are in slow_slurm_cluster.cpp).
#include <gtest/gtest.h>

#include "engine/run/network_fs.hpp"
#include "engine/run/slurm_client.hpp"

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

TEST(NetworkFs, NamesNetworkFileSystemsOnly) {
  EXPECT_EQ(network_fs_name(0x6969).value_or(""), "nfs");
  EXPECT_EQ(network_fs_name(long(0xFF534D42UL)).value_or(""), "cifs");
  EXPECT_EQ(network_fs_name(0x0BD00BD0).value_or(""), "lustre");
  EXPECT_FALSE(network_fs_name(0xEF53));      // ext4
  EXPECT_FALSE(network_fs_name(0x58465342));  // xfs
  EXPECT_FALSE(network_fs_name(0x01021994));  // tmpfs
  EXPECT_FALSE(network_file_system("/tmp/some/store/not/yet/made.sqlite"));
}

}  // namespace
}  // namespace dpiflow::run
