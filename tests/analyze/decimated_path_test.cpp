// The trajectory's decimation: at most kTrajectoryPoints points for any length, first and
// last point kept.
#include <gtest/gtest.h>

#include "decimated_path.h"

namespace edgep4 {
namespace {

// Point i of a path is (i, 0), so a kept point says which command it was.
std::vector<double> kept_indices(std::uint64_t n) {
  DecimatedPath path;
  for (std::uint64_t i = 0; i < n; ++i) path.add({static_cast<double>(i), 0.0});
  std::vector<double> out;
  for (const auto& p : path.points()) out.push_back(p.x_mm);
  return out;
}

std::vector<double> every(std::uint64_t stride, std::uint64_t up_to) {
  std::vector<double> out;
  for (std::uint64_t i = 0; i <= up_to; i += stride) out.push_back(static_cast<double>(i));
  return out;
}

TEST(DecimatedPath, ShortPathsAreKeptWhole) {
  static_assert(kTrajectoryPoints == 2048);
  EXPECT_EQ(kept_indices(2047), every(1, 2046));
  EXPECT_EQ(kept_indices(2048), every(1, 2047));
}

TEST(DecimatedPath, OnePointMoreHalvesTheGrid) {
  EXPECT_EQ(kept_indices(2049), every(2, 2048));  // 1 025 points, the last on the stride-2 grid
  EXPECT_EQ(kept_indices(4097), every(4, 4096));  // 1 025 points, the last on the stride-4 grid
}

TEST(DecimatedPath, ALastPointOffTheGridReplacesTheGridsLastAndStaysWithinTheBound) {
  // 4 096 commands: the stride-2 grid 0, 2, ..., 4094 is already 2 048 points, so the last
  // command, 4095, takes the place of 4094.
  std::vector<double> expected = every(2, 4092);
  expected.push_back(4095);
  EXPECT_EQ(kept_indices(4096), expected);
}

TEST(DecimatedPath, NeverMoreThanTheBound) {
  DecimatedPath path;
  for (std::uint64_t i = 0; i < 20000; ++i) {
    path.add({static_cast<double>(i), 0.0});
    const auto points = path.points();
    ASSERT_LE(points.size(), kTrajectoryPoints) << i + 1;
    ASSERT_EQ(points.back().x_mm, static_cast<double>(i)) << i + 1;
  }
}

}  // namespace
}  // namespace edgep4
