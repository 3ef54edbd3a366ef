#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <random>
#include <tuple>

#include "core/log_prob.hpp"
#include "core/semantic_classes.hpp"
#include "sensor/cloud/depth_points.hpp"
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
  d.at(2, 0) = 0.1f;  // below 0.3 m
  d.at(3, 0) = 50.f;  // beyond 12 m
  const DepthPoints p = depth_to_points(d, K_of(100, 1.5, 1));
  EXPECT_EQ(p.invalid, 4u);
  ASSERT_EQ(p.points.size(), 8u);
  // Pixel (0, 1) at 2 m: x = (0 − 1.5)/100·2, y = 0.
  EXPECT_NEAR(p.points[0].x(), -0.03f, 1e-6);
  EXPECT_NEAR(p.points[0].y(), 0.f, 1e-6);
  EXPECT_EQ(p.points[0].z(), 2.f);
}

TEST(DepthPoints, BandsOfRowsGiveTheSingleThreadedPointsInOrder) {
  // 640 × 480 with holes (NaN, zero, out of range) spread unevenly over the rows, so that the bands'
  // counts differ: every thread count gives the same points in the same order.
  DepthImage d(640, 480, 1, 0.f);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> z(0.5f, 8.f);
  for (int v = 0; v < d.height; ++v)
    for (int u = 0; u < d.width; ++u) {
      const unsigned r = rng() % 10;
      d.at(u, v) = v < 100 && r < 6 ? std::numeric_limits<float>::quiet_NaN() : r == 0 ? 0.f : r == 1 ? 40.f : z(rng);
    }
  const DepthPoints one = depth_to_points(d, K_of(400, 320, 240));
  EXPECT_GT(one.invalid, 50'000u);
  for (int t : {2, 3, 0}) {
    DepthPointsOptions o;
    o.threads = t;
    const DepthPoints many = depth_to_points(d, K_of(400, 320, 240), o);
    EXPECT_EQ(many.invalid, one.invalid) << "threads " << t;
    ASSERT_EQ(many.points.size(), one.points.size()) << "threads " << t;
    EXPECT_TRUE(many.points == one.points) << "threads " << t;
  }
}

TEST(VoxelFilter, OneCentroidPerCellInFirstSeenOrder) {
  const std::vector<Eigen::Vector3f> pts{{0.01f, 0.01f, 0.01f}, {0.03f, 0.01f, 0.01f}, {0.07f, 0.f, 0.f},
                                         {0.02f, 0.04f, 0.01f}, {-0.01f, 0.f, 0.f},    {20.f, 0.f, 0.f}};
  const auto c = voxel_filter(pts);
  ASSERT_EQ(c.size(), 3u);  // (0,0,0) cell with three points, (1,0,0), (−1,0,0); 20 m dropped
  EXPECT_NEAR(c[0].x(), 0.02f, 1e-6);
  EXPECT_NEAR(c[0].y(), 0.02f, 1e-6);
  EXPECT_NEAR(c[1].x(), 0.07f, 1e-6);
  EXPECT_NEAR(c[2].x(), -0.01f, 1e-6);
}

TEST(VoxelFilter, TwoThreadsGiveTheSingleThreadedCentroidsBitForBit) {
  // 300 000 points from a noisy "depth image" (rows of a wavy surface), so that voxels straddle the
  // halves' boundary; plus points of a few voxels that recur at the very start and the very end (the
  // merge re-adds a shared voxel's second-half points in order), NaN and out-of-cube points, and
  // coordinates near 0 where double sums round. Bit-identical centroids in the same order.
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.f, 0.004f);
  std::vector<Eigen::Vector3f> pts;
  const Eigen::Vector3f recurring[3] = {{0.013f, -0.021f, 1.502f}, {-1e-7f, 3e-8f, 2.01f}, {4.2f, 1.1f, 3.3f}};
  for (const auto& r : recurring) pts.push_back(r);
  for (int v = 0; v < 500; ++v)
    for (int u = 0; u < 600; ++u) {
      const float z = 2.f + 0.3f * std::sin(0.01f * u) + 0.2f * std::cos(0.013f * v) + noise(rng);
      pts.emplace_back((u - 300.f) / 400.f * z, (v - 250.f) / 400.f * z, z);
      if ((u * 7 + v) % 997 == 0) pts.emplace_back(std::numeric_limits<float>::quiet_NaN(), 0.f, 1.f);
      if ((u * 3 + v) % 1999 == 0) pts.emplace_back(50.f, 0.f, 1.f);  // outside the ±10 m cube
    }
  for (const auto& r : recurring)
    for (int k = 0; k < 3; ++k) pts.push_back(r + Eigen::Vector3f::Constant(1e-4f * k));
  const auto one = voxel_filter(pts, {}, 1), two = voxel_filter(pts, {}, 2), any = voxel_filter(pts, {}, 0);
  ASSERT_GT(one.size(), 3000u);
  ASSERT_EQ(two.size(), one.size());
  ASSERT_EQ(any.size(), one.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    ASSERT_EQ(std::memcmp(one[i].data(), two[i].data(), sizeof(float) * 3), 0) << "centroid " << i;
    ASSERT_EQ(std::memcmp(one[i].data(), any[i].data(), sizeof(float) * 3), 0) << "centroid " << i;
  }
  // The recurring voxels come first (first seen at the start) and average all their points.
  EXPECT_NEAR(one[0].x(), 0.013f + 0.75e-4f, 1e-6);
}

TEST(VoxelFilter, ManyCellsGrowTheTable) {
  std::vector<Eigen::Vector3f> pts;
  for (int x = 0; x < 100; ++x)
    for (int y = 0; y < 100; ++y) pts.emplace_back(0.05f * x + 0.025f, 0.05f * y + 0.025f, 1.f);
  EXPECT_EQ(voxel_filter(pts).size(), 10000u);
}

// Reference: a std::map keyed by std::floor cells, sums in point order, centroids in first-seen order.
std::vector<Eigen::Vector3f> voxel_reference(const std::vector<Eigen::Vector3f>& pts, double voxel, float ext) {
  struct Sum {
    double x = 0, y = 0, z = 0;
    std::uint32_t n = 0;
    std::size_t order = 0;
  };
  std::map<std::tuple<long, long, long>, Sum> cells;
  const float inv = static_cast<float>(1.0 / voxel);
  for (const auto& p : pts) {
    if (!(std::abs(p.x()) < ext && std::abs(p.y()) < ext && std::abs(p.z()) < ext)) continue;
    const auto key =
        std::make_tuple(long(std::floor(p.x() * inv)), long(std::floor(p.y() * inv)), long(std::floor(p.z() * inv)));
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

TEST(VoxelFilter, CubeEdgesAndTheWideKeyPathMatchTheReference) {
  // Points near ±10 m (the 32-bit key's extreme fields) and a ±1 km cube at 5 cm, whose fields need
  // the 64-bit keys: both paths give the reference's cells, sums and order.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 3000; ++i) {
    const float e = i % 2 ? 9.99999f : -9.99999f;
    pts.emplace_back(e - 0.02f * std::abs(u(rng)) * (e > 0 ? 1 : -1), 9.9f * u(rng),
                     -9.9999f + 0.01f * std::abs(u(rng)));
    pts.emplace_back(900.f * u(rng), 900.f * u(rng), 5.f * u(rng));
  }
  pts.emplace_back(10.f, 0.f, 0.f);  // on the boundary: dropped
  const auto narrow = voxel_filter(pts);
  const auto want_narrow = voxel_reference(pts, 0.05, 10.f);
  ASSERT_EQ(narrow.size(), want_narrow.size());
  for (std::size_t i = 0; i < narrow.size(); ++i) ASSERT_EQ(narrow[i], want_narrow[i]) << i;
  VoxelFilterOptions wide;
  wide.half_extent = 1000;
  const auto got = voxel_filter(pts, wide);
  const auto want = voxel_reference(pts, 0.05, 1000.f);
  ASSERT_EQ(got.size(), want.size());
  EXPECT_GT(got.size(), narrow.size() + 2000);
  for (std::size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i], want[i]) << i;
}

TEST(VoxelFilter, LargeOrganisedCloudGivesTheReferenceCentroids) {
  // Rows of a synthetic organised cloud with revisits, NaN and out-of-range points: the reference's bits.
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<Eigen::Vector3f> pts;
  for (int v = 0; v < 400; ++v)
    for (int c = 0; c < 700; ++c) {
      const float z = 1.f + 3.f * (0.5f + 0.5f * std::sin(0.01f * c + 0.03f * v));
      pts.emplace_back((c - 350) * 0.003f * z + 0.001f * u(rng), (v - 200) * 0.003f * z, z);
      if ((v * 700 + c) % 5003 == 0) pts.emplace_back(std::numeric_limits<float>::quiet_NaN(), 0.f, 1.f);
      if ((v * 700 + c) % 7001 == 0) pts.emplace_back(0.f, -12.f, 1.f);
    }
  const auto want = voxel_reference(pts, 0.05, 10.f);
  const auto got = voxel_filter(pts);
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i], want[i]) << "voxel " << i;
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

TEST(LogitProjection, ThreadsAndVisitOrderGiveIdenticalRows) {
  // Random logits on a coarser grid, pixels in random order (some outside, NaN): the row-ordered,
  // threaded loop gives the plain per-point loop's values (a reference written here) for any threads.
  ClassLogits L;
  L.width = 97;
  L.height = 61;
  L.image_width = 400;
  L.image_height = 250;
  L.num_classes = 16;
  std::mt19937 rng(9);
  std::normal_distribution<float> g(0.f, 3.f);
  L.data.resize(std::size_t(16) * L.width * L.height);
  for (float& v : L.data) v = g(rng);
  std::uniform_real_distribution<float> ux(-5.f, 405.f), uy(-5.f, 255.f);
  std::vector<Eigen::Vector2f> px(5000);
  for (auto& p : px) p = Eigen::Vector2f(ux(rng), uy(rng));
  px[17] = Eigen::Vector2f(std::numeric_limits<float>::quiet_NaN(), 3.f);
  std::vector<float> ref(px.size() * 16, 1.f / 16);
  std::vector<int> ref_am(px.size(), -1);
  const float sx = float(L.width) / L.image_width, sy = float(L.height) / L.image_height;
  for (std::size_t i = 0; i < px.size(); ++i) {
    const float u = px[i].x(), v = px[i].y();
    if (!(u >= 0 && v >= 0 && u < L.image_width && v < L.image_height)) continue;
    const float gx = std::clamp((u + 0.5f) * sx - 0.5f, 0.f, float(L.width - 1));
    const float gy = std::clamp((v + 0.5f) * sy - 0.5f, 0.f, float(L.height - 1));
    const int x0 = std::min(int(gx), L.width - 2), y0 = std::min(int(gy), L.height - 2);
    const float ax = gx - x0, ay = gy - y0;
    const float w00 = (1 - ax) * (1 - ay), w10 = ax * (1 - ay), w01 = (1 - ax) * ay, w11 = ax * ay;
    float l[16], p[16], lmax = -std::numeric_limits<float>::infinity(), sum = 0;
    for (int c = 0; c < 16; ++c) {
      const float* P = L.plane(c);
      const std::size_t r0 = std::size_t(y0) * L.width, r1 = r0 + L.width;
      l[c] = w00 * P[r0 + x0] + w10 * P[r0 + x0 + 1] + w01 * P[r1 + x0] + w11 * P[r1 + x0 + 1];
      lmax = std::max(lmax, l[c]);
    }
    for (int c = 0; c < 16; ++c) p[c] = fast_exp(0.25f * (l[c] - lmax));
    for (int c = 0; c < 16; ++c) sum += p[c];
    int best = 0;
    for (int c = 0; c < 16; ++c) {
      ref[i * 16 + c] = p[c] / sum;
      if (ref[i * 16 + c] > ref[i * 16 + best]) best = c;
    }
    ref_am[i] = best;
  }
  for (int t : {1, 2, 3, 0}) {
    LogitProjectionOptions o;
    o.threads = t;
    std::vector<float> probs;
    std::vector<int> am;
    project_logits(px, L, 16, probs, am, o);
    ASSERT_EQ(probs.size(), ref.size());
    std::size_t diff = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) diff += probs[i] != ref[i];
    EXPECT_EQ(diff, 0u) << "threads " << t;
    EXPECT_EQ(am, ref_am) << "threads " << t;
  }
  EXPECT_EQ(ref_am[17], -1);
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
  EXPECT_NEAR(p.height(Eigen::Vector3f(0, 0, 2)), 0.f, 1e-6);  // 2 m in front = on the floor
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

TEST(GroundPlane, FloorFromDepthIsTheLowestPlaneNotTheBiggest) {
  // A level camera (y down): the floor 1.4 m below, a large table top 0.6 m below it and nearer, a
  // wall at 5 m. The table holds more upward-facing pixels than the floor.
  const int W = 640, H = 480;
  const double f = 300, cx = 319.5, cy = 239.5;
  DepthImage depth(W, H, 1);
  int table_px = 0, floor_px = 0;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const double dx = (u - cx) / f, dy = (v - cy) / f;
      double z = 5;  // wall
      int hit = 0;
      if (dy > 0 && 1.4 / dy < z) z = 1.4 / dy, hit = 1;
      if (dy > 0 && 0.6 / dy < z && 0.6 / dy > 0.8 && 0.6 / dy < 2 && std::abs(dx * 0.6 / dy) < 0.8)
        z = 0.6 / dy, hit = 2;
      depth.at(u, v) = float(z);
      table_px += hit == 2, floor_px += hit == 1;
    }
  ASSERT_GT(table_px, floor_px);  // 56 700 against 43 140
  const Eigen::Matrix3d K = K_of(f, cx, cy);
  const auto floor = floor_from_depth(depth, K);
  ASSERT_TRUE(floor);
  EXPECT_NEAR(floor->d, 1.4f, 0.01f);
  EXPECT_NEAR(floor->n.y(), -1.f, 1e-3f);
  FloorFromDepthOptions biggest;
  biggest.ransac.min_support_of_best = 1.0;
  const auto table = floor_from_depth(depth, K, biggest);
  ASSERT_TRUE(table);
  EXPECT_NEAR(table->d, 0.6f, 0.01f);
  // Nothing horizontal in view, or no depth: no floor.
  EXPECT_FALSE(floor_from_depth(DepthImage(W, H, 1, 3.0f), K));
  EXPECT_FALSE(floor_from_depth(DepthImage(W, H, 1, std::numeric_limits<float>::quiet_NaN()), K));
}

TEST(GroundPlane, ExtrinsicsFromTheFloorPutItAtZeroWithTheCameraAbove) {
  // A camera 2.5 m up, pitched 35° down and rolled 5°: its floor points, found back by RANSAC, give a
  // pose under which they lie at z = 0, the camera at z = 2.5 and world up is the true up.
  const Eigen::Matrix3d R_true = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(-M_PI / 2 - 35 * M_PI / 180, Eigen::Vector3d::UnitX()) *
                                  Eigen::AngleAxisd(5 * M_PI / 180, Eigen::Vector3d::UnitZ()))
                                     .toRotationMatrix();
  Eigen::Isometry3d T_true = Eigen::Isometry3d::Identity();
  T_true.linear() = R_true;
  T_true.translation() = Eigen::Vector3d(3, -1, 2.5);
  std::vector<Eigen::Vector3f> pts;
  std::vector<Eigen::Vector3d> floor_cam;
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 60; ++j) {
      const Eigen::Vector3d pc = T_true.inverse() * Eigen::Vector3d(3 + 0.1 * (i - 30), -1 + 0.1 * j, 0);
      if (pc.z() > 0.3) floor_cam.push_back(pc), pts.push_back(pc.cast<float>());
    }
  ASSERT_GT(pts.size(), 1000u);
  const auto ground = ransac_ground(pts);
  ASSERT_TRUE(ground);
  const Eigen::Isometry3d T = T_world_camera_from_ground(*ground);
  EXPECT_NEAR(T.linear().determinant(), 1.0, 1e-9);
  EXPECT_NEAR(T.translation().z(), 2.5, 1e-3);
  for (std::size_t k = 0; k < floor_cam.size(); k += 97) EXPECT_NEAR((T * floor_cam[k]).z(), 0.0, 1e-3);
  EXPECT_GT((T.linear().transpose() * Eigen::Vector3d::UnitZ()).dot(R_true.transpose() * Eigen::Vector3d::UnitZ()),
            0.99999);
  // The optical axis points along world +x, level.
  EXPECT_NEAR((T.linear() * Eigen::Vector3d::UnitZ()).y(), 0.0, 1e-9);
  EXPECT_GT((T.linear() * Eigen::Vector3d::UnitZ()).x(), 0.5);
  // And back: the pose's floor is the plane it came from.
  const Plane back = ground_from_extrinsics(T);
  EXPECT_NEAR((back.n - ground->n).norm(), 0.f, 1e-5);
  EXPECT_NEAR(back.d, ground->d, 1e-5);
}

TEST(EuclideanCluster, StopsAtGaps) {
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 20; ++i) pts.emplace_back(0.04f * i, 0, 2);     // object, 4 cm spacing
  for (int i = 0; i < 20; ++i) pts.emplace_back(0.04f * i, 0, 2.5f);  // 50 cm behind
  const auto c = grow_cluster(pts, 3, ClusterTolerance{0.05, 0.0021, 1.5});
  ASSERT_EQ(c.size(), 20u);
  EXPECT_EQ(c.front(), 0u);
  EXPECT_EQ(c.back(), 19u);
}

// Region growing with the rule the KD-tree version used, by brute force (d² < r² in float, nanoflann's
// operation order).
std::vector<std::uint32_t> cluster_reference(const std::vector<Eigen::Vector3f>& pts, std::uint32_t seed,
                                             const ClusterTolerance& tol) {
  std::vector<char> in(pts.size(), 0);
  std::vector<std::uint32_t> frontier{seed}, out;
  in[seed] = 1;
  while (!frontier.empty()) {
    const std::uint32_t i = frontier.back();
    frontier.pop_back();
    out.push_back(i);
    const double r = tol.at(pts[i].norm());
    const float r2 = static_cast<float>(r * r);
    for (std::uint32_t j = 0; j < pts.size(); ++j) {
      float d = 0;
      const float a = pts[i].x() - pts[j].x(), b = pts[i].y() - pts[j].y(), c = pts[i].z() - pts[j].z();
      d += a * a;
      d += b * b;
      d += c * c;
      if (!in[j] && d < r2) in[j] = 1, frontier.push_back(j);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(EuclideanCluster, GridEqualsBruteForceRegionGrowing) {
  // Clumps at 1–9 m (range-dependent radius), points on the radius, duplicates, NaN, a far outlier.
  std::mt19937 rng(21);
  std::normal_distribution<float> g(0.f, 0.06f);
  std::vector<Eigen::Vector3f> pts;
  for (int clump = 0; clump < 12; ++clump) {
    const Eigen::Vector3f c(0.3f * clump - 1.5f, 0.1f * clump, 1.f + 0.7f * clump);
    for (int i = 0; i < 150; ++i) pts.push_back(c + Eigen::Vector3f(g(rng), g(rng), g(rng)));
  }
  for (int i = 0; i < 30; ++i) pts.emplace_back(0.075f * i, -1.f, 2.f);  // spacing = 1.5 × 5 cm exactly-ish
  pts.push_back(pts[5]);
  pts.emplace_back(std::numeric_limits<float>::quiet_NaN(), 0.f, 2.f);
  pts.emplace_back(300.f, 0.f, 400.f);
  for (double factor : {1.5, 2.5})
    for (std::uint32_t seed : {0u, 700u, 1500u, 1801u, static_cast<std::uint32_t>(pts.size() - 3)}) {
      const ClusterTolerance tol{0.05, 0.0021, factor};
      EXPECT_EQ(grow_cluster(pts, seed, tol), cluster_reference(pts, seed, tol)) << factor << " " << seed;
    }
  EXPECT_EQ(grow_cluster(pts, static_cast<std::uint32_t>(pts.size() - 2), ClusterTolerance{}),
            std::vector<std::uint32_t>{static_cast<std::uint32_t>(pts.size() - 2)});  // NaN seed: alone
  EXPECT_TRUE(grow_cluster(pts, static_cast<std::uint32_t>(pts.size()), ClusterTolerance{}).empty());
}

}  // namespace
}  // namespace edgescene::sensor::cloud
