// The start-up check of an MPI farm: same binary, same scenario file, a results folder every rank sees.
#include "scenarios/studies/farm/farm_identity.h"

#include <gtest/gtest.h>

#include "tests/scenarios/cli_test_util.h"

namespace vgdr::scenarios {
namespace {
namespace fs = std::filesystem;
using vgdr::testing::TempDir;
using vgdr::testing::write_text;

TEST(FileFingerprint, SameBytesSameValueOtherBytesOtherValueMissingFileNothing) {
  TempDir tmp;
  write_text(tmp / "a", "vgdr scenario\n");
  write_text(tmp / "b", "vgdr scenario\n");
  write_text(tmp / "c", "vgdr scenariO\n");
  ASSERT_TRUE(file_fingerprint(tmp / "a").has_value());
  EXPECT_EQ(file_fingerprint(tmp / "a"), file_fingerprint(tmp / "b"));
  EXPECT_NE(file_fingerprint(tmp / "a"), file_fingerprint(tmp / "c"));
  EXPECT_FALSE(file_fingerprint(tmp / "missing").has_value());
}

RankIdentity rank(int r, std::uint64_t binary, std::uint64_t scenario, bool sees = true) {
  return {r, "node" + std::to_string(r), binary, scenario, sees, 1};
}

TEST(FarmIdentity, AgreeingRanksPass) {
  EXPECT_EQ(farm_identity_error({rank(0, 1, 2), rank(1, 1, 2), rank(2, 1, 2)}, "s.toml", "out"), "");
}

TEST(FarmIdentity, EachDisagreementNamesTheRankItsHostAndWhatDiffers) {
  RankIdentity unreadable = rank(3, 1, 2);
  unreadable.scenario.reset();
  const std::string e = farm_identity_error(
      {rank(0, 1, 2), rank(1, 9, 2), rank(2, 1, 7), unreadable, rank(4, 1, 2, false)}, "/shared/s.toml", "/shared/out");
  EXPECT_NE(e.find("no run was started"), std::string::npos) << e;
  EXPECT_NE(e.find("rank 1 on node1: runs a different vgdr binary"), std::string::npos) << e;
  EXPECT_NE(e.find("rank 2 on node2: reads a different scenario file /shared/s.toml"), std::string::npos) << e;
  EXPECT_NE(e.find("rank 3 on node3: cannot read the scenario file /shared/s.toml"), std::string::npos) << e;
  EXPECT_NE(e.find("rank 4 on node4: cannot see the results folder /shared/out"), std::string::npos) << e;
}

}  // namespace
}  // namespace vgdr::scenarios
