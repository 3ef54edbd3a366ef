#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <tuple>

#include "core/semantic_classes.hpp"
#include "sensor/cloud/depth_points.hpp"
#include "sensor/cloud/detection_fusion.hpp"
#include "sensor/cloud/euclidean_cluster.hpp"
#include "sensor/cloud/ground_plane.hpp"
#include "sensor/cloud/logit_projection.hpp"
#include "sensor/cloud/outlier_filter.hpp"
#include "sensor/cloud/voxel_filter.hpp"

namespace edgescene::sensor::cloud {
namespace {

Eigen::Matrix3d K_of(double f, double cx, double cy) {
  Eigen::Matrix3d K;
  K << f, 0, cx, 0, f, cy, 0, 0, 1;
  return K;
}

TEST(DepthPoints, BackProjectsAndCountsInvalid) {
  DepthImage d(4, 3, 1, 2.0f);
  d.at(0, 0) = std::numeric_limits<float>::quiet_NaN();
  d.at(1, 0) = 0;
  d.at(2, 0) = 0.1f;   // below 0.3 m
  d.at(3, 0) = 50.f;   // beyond 12 m
  const DepthPoints p = depth_to_points(d, K_of(100, 1.5, 1));
  EXPECT_EQ(p.invalid, 4u);
  ASSERT_EQ(p.points.size(), 8u);
  // Pixel (0, 1) at 2 m: x = (0 − 1.5)/100·2, y = 0.
  EXPECT_NEAR(p.points[0].x(), -0.03f, 1e-6);
  EXPECT_NEAR(p.points[0].y(), 0.f, 1e-6);
  EXPECT_EQ(p.points[0].z(), 2.f);
}

TEST(VoxelFilter, OneCentroidPerCellInFirstSeenOrder) {
  const std::vector<Eigen::Vector3f> pts{{0.01f, 0.01f, 0.01f}, {0.03f, 0.01f, 0.01f}, {0.07f, 0.f, 0.f},
                                         {0.02f, 0.04f, 0.01f}, {-0.01f, 0.f, 0.f}, {20.f, 0.f, 0.f}};
  const auto c = voxel_filter(pts);
  ASSERT_EQ(c.size(), 3u);  // (0,0,0) cell with three points, (1,0,0), (−1,0,0); 20 m dropped
  EXPECT_NEAR(c[0].x(), 0.02f, 1e-6);
  EXPECT_NEAR(c[0].y(), 0.02f, 1e-6);
  EXPECT_NEAR(c[1].x(), 0.07f, 1e-6);
  EXPECT_NEAR(c[2].x(), -0.01f, 1e-6);
}

TEST(VoxelFilter, ManyCellsGrowTheTable) {
  std::vector<Eigen::Vector3f> pts;
  for (int x = 0; x < 100; ++x)
    for (int y = 0; y < 100; ++y) pts.emplace_back(0.05f * x + 0.025f, 0.05f * y + 0.025f, 1.f);
  EXPECT_EQ(voxel_filter(pts).size(), 10000u);
}

// Reference: a std::map keyed by std::floor cells, sums in point order, centroids in first-seen order.
std::vector<Eigen::Vector3f> voxel_reference(const std::vector<Eigen::Vector3f>& pts, double voxel, float ext) {
  struct Sum { double x = 0, y = 0, z = 0; std::uint32_t n = 0; std::size_t order = 0; };
  std::map<std::tuple<long, long, long>, Sum> cells;
  const float inv = static_cast<float>(1.0 / voxel);
  for (const auto& p : pts) {
    if (!(std::abs(p.x()) < ext && std::abs(p.y()) < ext && std::abs(p.z()) < ext)) continue;
    const auto key = std::make_tuple(long(std::floor(p.x() * inv)), long(std::floor(p.y() * inv)), long(std::floor(p.z() * inv)));
    auto [it, fresh] = cells.try_emplace(key);
    if (fresh) it->second.order = cells.size() - 1;
    it->second.x += p.x(), it->second.y += p.y(), it->second.z += p.z(), ++it->second.n;
  }
  std::vector<Eigen::Vector3f> out(cells.size());
  for (const auto& [k, s] : cells) out[s.order] = Eigen::Vector3f(float(s.x / s.n), float(s.y / s.n), float(s.z / s.n));
  return out;
}

TEST(VoxelFilter, BitIdenticalToAnOrderedReferenceWithRunsAndRevisits) {
  // Runs of points in one cell (the register-held sums), returns to earlier cells, negative
  // coordinates, values far apart in magnitude (the summation order matters), out-of-range and NaN.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<Eigen::Vector3f> pts;
  for (int run = 0; run < 4000; ++run) {
    const Eigen::Vector3f c(u(rng), u(rng), 2.f + u(rng));
    const int len = 1 + static_cast<int>(rng() % 12);
    for (int k = 0; k < len; ++k) pts.push_back(c + 0.01f * Eigen::Vector3f(u(rng), u(rng), u(rng)));
    if (run % 97 == 0) pts.emplace_back(std::numeric_limits<float>::quiet_NaN(), 0.f, 1.f);
    if (run % 89 == 0) pts.emplace_back(0.f, 11.f, 1.f);
    if (run % 13 == 0) pts.emplace_back(1e-7f * u(rng), 3e-8f, 0.04f);
  }
  const auto got = voxel_filter(pts);
  const auto want = voxel_reference(pts, 0.05, 10.f);
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(got[i].x(), want[i].x()) << i;
    ASSERT_EQ(got[i].y(), want[i].y()) << i;
    ASSERT_EQ(got[i].z(), want[i].z()) << i;
  }
}

TEST(OutlierFilter, RemovesIsolatedPointsKeepsTheSurface) {
  std::vector<Eigen::Vector3f> pts;
  for (int x = 0; x < 30; ++x)
    for (int y = 0; y < 30; ++y) pts.emplace_back(0.05f * x, 0.05f * y, 2.f);
  pts.emplace_back(0.7f, 0.7f, 2.6f);  // 60 cm off the plane
  pts.emplace_back(3.f, 3.f, 2.f);
  const auto keep = statistical_outlier_inliers(pts);
  EXPECT_EQ(std::count(keep.begin(), keep.end(), 900u), 0);
  EXPECT_EQ(std::count(keep.begin(), keep.end(), 901u), 0);
  EXPECT_GT(keep.size(), 800u);  // the plane's interior stays; some edge/corner points may go (mean + 0.5σ)
  EXPECT_EQ(std::count(keep.begin(), keep.end(), 15u * 30 + 15), 1);
}

TEST(LogitProjection, BilinearTemperedSoftmax) {
  ClassLogits L;
  L.width = 2;
  L.height = 1;
  L.num_classes = semantic::kNumClasses;
  L.image_width = 2;
  L.image_height = 1;
  L.data.assign(std::size_t(16) * 2, 0.f);
  L.plane(semantic::kChair)[0] = 8;  // left cell: chair logit 8
  L.plane(semantic::kTable)[1] = 8;  // right cell: table logit 8
  std::vector<float> probs;
  std::vector<int> am;
  const std::vector<Eigen::Vector2f> px{{0.f, 0.f}, {0.5f, 0.f}, {5.f, 0.f}};
  project_logits(px, L, 16, probs, am);
  // Pixel 0: chair logit 8 → p_chair = e² / (e² + 15) with T = 0.25.
  const float e2 = std::exp(2.f);
  EXPECT_NEAR(probs[semantic::kChair], e2 / (e2 + 15), 1e-4);
  EXPECT_EQ(am[0], semantic::kChair);
  // Pixel 0.5: halfway, chair = table = 4 → p = e / (2e + 14).
  EXPECT_NEAR(probs[16 + semantic::kChair], std::exp(1.f) / (2 * std::exp(1.f) + 14), 1e-4);
  EXPECT_NEAR(probs[16 + semantic::kTable], probs[16 + semantic::kChair], 1e-6);
  // Outside: uniform, argmax −1.
  EXPECT_NEAR(probs[32], 1.f / 16, 1e-7);
  EXPECT_EQ(am[2], -1);
}

TEST(LogitProjection, ThirtyTwoClassLogitsMergeIntoTheTaxonomy) {
  const auto m = logit_class_map(32, 16);
  EXPECT_EQ(m[14], semantic::kPerson);
  EXPECT_EQ(m[2], semantic::kFloor);
  EXPECT_THROW(logit_class_map(7, 16), std::invalid_argument);
}

TEST(GroundPlane, FromExtrinsicsGivesHeightAboveFloor) {
  // Camera 2 m above the floor, looking straight down (camera z = −world z, camera y = −world y).
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  T.translation() = Eigen::Vector3d(1, 2, 2);
  const Plane p = ground_from_extrinsics(T);
  EXPECT_NEAR(p.height(Eigen::Vector3f(0, 0, 2)), 0.f, 1e-6);     // 2 m in front = on the floor
  EXPECT_NEAR(p.height(Eigen::Vector3f(0.3f, 0, 1.5f)), 0.5f, 1e-6);
}

TEST(GroundPlane, RansacFindsTheFloorBelowTheCamera) {
  std::vector<Eigen::Vector3f> pts;
  // Floor 1.5 m below the camera (y down), tilted camera irrelevant; plus a wall at z = 4.
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) {
      pts.emplace_back(-1 + 0.05f * i, 1.5f, 1 + 0.075f * j);
      if (i < 30) pts.emplace_back(-1 + 0.05f * i, 1.5f - 0.05f * j, 4.f);
    }
  const auto p = ransac_ground(pts);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->n.y(), -1.f, 1e-3);
  EXPECT_NEAR(p->d, 1.5f, 1e-3);
  EXPECT_FALSE(ransac_ground(std::vector<Eigen::Vector3f>{{0, 0, 1}}));
}

TEST(EuclideanCluster, StopsAtGaps) {
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 20; ++i) pts.emplace_back(0.04f * i, 0, 2);        // object, 4 cm spacing
  for (int i = 0; i < 20; ++i) pts.emplace_back(0.04f * i, 0, 2.5f);     // 50 cm behind
  const auto c = grow_cluster(pts, 3, ClusterTolerance{0.05, 0.0021, 1.5});
  ASSERT_EQ(c.size(), 20u);
  EXPECT_EQ(c.front(), 0u);
  EXPECT_EQ(c.back(), 19u);
}

TEST(DetectionFusion, OnlyTheObjectsOwnPointsTakeTheBoxClass) {
  // A chair (z = 2 m) in front of a wall (z = 3.5 m); both project inside the box.
  std::vector<Eigen::Vector3f> pts;
  std::vector<Eigen::Vector2f> px;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) {
      pts.emplace_back(-0.2f + 0.04f * i, -0.2f + 0.04f * j, 2.f);
      pts.emplace_back(-0.4f + 0.08f * i, -0.4f + 0.08f * j, 3.5f);
    }
  const Eigen::Matrix3d K = K_of(400, 200, 200);
  px = project_to_image(pts, K);
  const int C = 16;
  std::vector<float> probs(pts.size() * C, 1.f / C);
  std::vector<int> am(pts.size(), semantic::kWall);
  std::vector<char> fixed(pts.size(), 0);
  Detection chair;
  chair.box = Eigen::Vector4d(100, 100, 300, 300);
  chair.score = 0.9;
  chair.cls = semantic::kChair;
  DetectionFusionInput in{pts, px, am, fixed, 1.0 / 400, semantic::kPerson};
  const auto st = fuse_detections(in, {chair}, C, probs);
  EXPECT_GT(st.fused, 50u);
  int chair_near = 0, chair_far = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const float* row = probs.data() + i * C;
    const bool is_chair = std::max_element(row, row + C) - row == semantic::kChair;
    (pts[i].z() < 3 ? chair_near : chair_far) += is_chair;
  }
  EXPECT_GT(chair_near, 50);  // the box centre's Gaussian weight decides near the box edges
  EXPECT_EQ(chair_far, 0);
}

}  // namespace
}  // namespace edgescene::sensor::cloud
