#include "eval/datasets/organised_cloud.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "test_data.hpp"

namespace edgescene::eval {
namespace {

/// A 64 × 48 organised cloud of a tilted plane seen by K (fx 80, fy 90, cx 31.5, cy 23.5), every
/// fifth point missing (NaN), colour = (u, v, 7).
PointCloudData synthetic_cloud() {
  PointCloudData c;
  c.width = 64;
  c.height = 48;
  for (int v = 0; v < 48; ++v)
    for (int u = 0; u < 64; ++u) {
      const float z = 2.0f + 0.01f * u + 0.02f * v;
      const bool missing = (u + v * 64) % 5 == 0;
      const float nan = std::numeric_limits<float>::quiet_NaN();
      c.points.push_back(missing ? Eigen::Vector3f(nan, nan, nan)
                                 : Eigen::Vector3f((u - 31.5f) * z / 80.f, (v - 23.5f) * z / 90.f, z));
      c.colors.push_back({std::uint8_t(u), std::uint8_t(v), 7});
    }
  return c;
}

TEST(OrganisedCloud, RecoversIntrinsicsColourAndDepth) {
  const OrganisedRgbd f = rgbd_from_organised_cloud(synthetic_cloud());
  EXPECT_NEAR(f.K(0, 0), 80, 1e-3);
  EXPECT_NEAR(f.K(1, 1), 90, 1e-3);
  EXPECT_NEAR(f.K(0, 2), 31.5, 1e-3);
  EXPECT_NEAR(f.K(1, 2), 23.5, 1e-3);
  EXPECT_LT(f.fit_rms_px, 1e-3);
  EXPECT_EQ(f.fit_points, std::size_t(3072 - 615));  // every fifth of 3072 points is NaN
  ASSERT_EQ(f.rgb.width, 64);
  ASSERT_EQ(f.depth.height, 48);
  EXPECT_EQ(f.rgb.at(11, 20, 0), 11);
  EXPECT_EQ(f.rgb.at(11, 20, 1), 20);
  EXPECT_EQ(f.rgb.at(11, 20, 2), 7);
  EXPECT_FLOAT_EQ(f.depth.at(11, 20), 2.0f + 0.01f * 11 + 0.02f * 20);
  EXPECT_EQ(f.depth.at(0, 0), 0.f);  // missing point → invalid depth
}

TEST(OrganisedCloud, RejectsUnorganisedColourlessOrEmptyClouds) {
  PointCloudData c = synthetic_cloud();
  c.height = 1;
  c.width = 64 * 48;
  EXPECT_THROW(rgbd_from_organised_cloud(c), std::invalid_argument);
  c = synthetic_cloud();
  c.colors.clear();
  EXPECT_THROW(rgbd_from_organised_cloud(c), std::invalid_argument);
  c = synthetic_cloud();
  for (auto& p : c.points) p.setConstant(std::numeric_limits<float>::quiet_NaN());
  EXPECT_THROW(rgbd_from_organised_cloud(c), std::invalid_argument);
  c = synthetic_cloud();
  c.points.pop_back();
  EXPECT_THROW(rgbd_from_organised_cloud(c), std::invalid_argument);
}

TEST(OrganisedCloud, FivePeopleFitMatchesTheReadme) {
  ES_REQUIRE_DATA(path, "rgbd/pcl-five-people/five_people.pcd");
  const OrganisedRgbd f = rgbd_from_organised_cloud(read_pcd(path));
  // README: fx = fy = 525, cx = 319.5, cy = 239.5; 77.8 % of 307 200 points finite.
  EXPECT_NEAR(f.K(0, 0), 525, 0.5);
  EXPECT_NEAR(f.K(1, 1), 525, 0.5);
  EXPECT_NEAR(f.K(0, 2), 319.5, 0.5);
  EXPECT_NEAR(f.K(1, 2), 239.5, 0.5);
  EXPECT_LT(f.fit_rms_px, 0.05);
  EXPECT_NEAR(double(f.fit_points) / (640.0 * 480.0), 0.778, 0.002);
}

}  // namespace
}  // namespace edgescene::eval
