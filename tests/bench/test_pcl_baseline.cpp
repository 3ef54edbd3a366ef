#include <gtest/gtest.h>

#include "bench/pcl_baseline.hpp"

namespace edgescene::bench {
namespace {

TEST(PclBaseline, FiltersWhenBuiltWithPcl) {
  // A dense 0.5 m cube (1 cm grid) and a few far outliers.
  std::vector<Eigen::Vector3f> pts;
  for (int x = 0; x < 50; ++x)
    for (int y = 0; y < 50; ++y)
      for (int z = 0; z < 50; ++z) pts.emplace_back(0.01f * x + 0.005f, 0.01f * y + 0.005f, 0.01f * z + 0.005f);
  for (int i = 0; i < 5; ++i) pts.emplace_back(3.f + i, -2.f, 1.f);
  const auto run = run_pcl_filters(pts);
  ASSERT_EQ(run.has_value(), pcl_available());
  if (!run) GTEST_SKIP() << "built without PCL (EDGESCENE_WITH_PCL=1 scripts/setup, then reconfigure)";
  EXPECT_LE(run->points_out, 10u * 10u * 10u);  // at most one point per 5 cm voxel of the cube
  EXPECT_GT(run->points_out, 250u);             // SOR at 0.5σ may drop the faces of the cube, not its 8³ interior
  EXPECT_GE(run->ms, 0);
}

}  // namespace
}  // namespace edgescene::bench
