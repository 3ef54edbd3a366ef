#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "test_data.hpp"

namespace {

using nlohmann::json;

TEST(CmdBenchCloud, JsonHasTheDesignKeysAndPositiveNumbers) {
  const auto r = edgescene::test::run_cli("bench cloud --json --reps 2");
  ASSERT_EQ(r.rc, 0) << r.err;
  const json j = json::parse(r.out);  // stdout is exactly one JSON object
  ASSERT_TRUE(j.is_object());
  ASSERT_TRUE(j["total_ms"].is_number());
  EXPECT_GT(j["total_ms"].get<double>(), 0);
  ASSERT_TRUE(j["stages"].is_object());
  double sum = 0;
  for (const char* stage :
       {"depth_to_points", "voxel_filter", "outlier_removal", "logit_projection", "ground_plane", "detection_fusion"}) {
    ASSERT_TRUE(j["stages"].contains(stage)) << stage;
    ASSERT_TRUE(j["stages"][stage].is_number()) << stage;
    EXPECT_GE(j["stages"][stage].get<double>(), 0) << stage;
    sum += j["stages"][stage].get<double>();
  }
  EXPECT_GT(sum, 0);
  ASSERT_TRUE(j.contains("pcl_ms"));
  ASSERT_TRUE(j.contains("ratio_pcl"));
  if (!j["pcl_ms"].is_null()) {  // built with PCL
    EXPECT_GT(j["pcl_ms"].get<double>(), 0);
    EXPECT_GT(j["ratio_pcl"].get<double>(), 0);
    // Both chains filter the same points with the same parameters.
    EXPECT_EQ(j["pcl_points"].get<long>(), j["inliers"].get<long>());
  } else {
    EXPECT_TRUE(j["ratio_pcl"].is_null());
  }
  // The 848 × 480 frame: every pixel counted, fewer voxels than points, fewer inliers than voxels.
  EXPECT_EQ(j["pixels"].get<long>(), 848L * 480);
  EXPECT_GT(j["points"].get<long>(), j["voxels"].get<long>());
  EXPECT_GE(j["voxels"].get<long>(), j["inliers"].get<long>());
  EXPECT_GT(j["inliers"].get<long>(), 1000);
  EXPECT_GT(j["floor_points"].get<long>(), 0);
  EXPECT_GT(j["boxes"].get<long>(), 0);
}

TEST(CmdBenchCloud, RejectsBadReps) {
  const auto r = edgescene::test::run_cli("bench cloud --json --reps 0");
  EXPECT_NE(r.rc, 0);
}

TEST(CmdBenchCloud, ReportsTheThreadedRunBesideTheSingleThreadedOne) {
  const auto r = edgescene::test::run_cli("bench cloud --json --reps 1 --threads 2");
  ASSERT_EQ(r.rc, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["threads"].get<int>(), 1);
  ASSERT_TRUE(j["threaded"].is_object());
  EXPECT_EQ(j["threaded"]["threads"].get<int>(), 2);
  EXPECT_GT(j["threaded"]["total_ms"].get<double>(), 0);
  EXPECT_TRUE(j["threaded"]["stages"].contains("outlier_removal"));
  EXPECT_EQ(j["threaded"].contains("ratio_pcl"), !j["pcl_ms"].is_null());
  const auto single = edgescene::test::run_cli("bench cloud --json --reps 1 --threads 1");
  ASSERT_EQ(single.rc, 0) << single.err;
  EXPECT_TRUE(json::parse(single.out)["threaded"].is_null());
}

}  // namespace
