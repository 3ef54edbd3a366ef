#include "sensor/cloud/grid_knn.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "sensor/cloud/outlier_filter.hpp"
#include "sensor/cloud/point_kdtree.hpp"
#include "sensor/cloud/voxel_filter.hpp"
#include "sensor/cloud/depth_points.hpp"
#include "sim/room_depth.hpp"

namespace edgescene::sensor::cloud {
namespace {

// Brute force with the same float operations (sorted squared distances, ascending sqrt sum).
std::vector<float> brute_force(const std::vector<Eigen::Vector3f>& pts, int K) {
  std::vector<float> out(pts.size());
  std::vector<float> d;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    d.clear();
    for (std::size_t j = 0; j < pts.size(); ++j) {
      if (i == j) continue;
      float r = 0;
      const float a = pts[i].x() - pts[j].x(), b = pts[i].y() - pts[j].y(), c = pts[i].z() - pts[j].z();
      r += a * a;
      r += b * b;
      r += c * c;
      d.push_back(r);
    }
    std::sort(d.begin(), d.end());
    const int m = std::min<int>(K, static_cast<int>(d.size()));
    float s = 0;
    for (int k = 0; k < m; ++k) s += std::sqrt(d[k]);
    out[i] = m ? s / m : 0.f;
  }
  return out;
}

// The KD-tree version the grid replaced (nanoflann, k + 1 including the point itself).
std::vector<float> kdtree(const std::vector<Eigen::Vector3f>& pts, int K) {
  PointSpanAdaptor adaptor{pts};
  PointKdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  tree.buildIndex();
  std::vector<float> out(pts.size());
  std::vector<std::uint32_t> idx(K + 1);
  std::vector<float> d2(K + 1);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    nanoflann::KNNResultSet<float, std::uint32_t> rs(K + 1);
    rs.init(idx.data(), d2.data());
    tree.findNeighbors(rs, pts[i].data(), nanoflann::SearchParams(32, 0, false));
    float s = 0;
    int m = 0;
    for (std::size_t j = 0; j < rs.size(); ++j)
      if (idx[j] != i) s += std::sqrt(d2[j]), ++m;
    out[i] = m ? s / m : 0.f;
  }
  return out;
}

void expect_identical(const std::vector<float>& a, const std::vector<float>& b) {
  ASSERT_EQ(a.size(), b.size());
  std::size_t diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff += a[i] != b[i];
  EXPECT_EQ(diff, 0u) << "of " << a.size();
}

TEST(GridKnn, RandomCloudMatchesBruteForceExactly) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<Eigen::Vector3f> pts(1500);
  for (auto& p : pts) p = Eigen::Vector3f(u(rng), u(rng), 0.3f * u(rng));
  for (double cell : {0.03, 0.1, 0.5}) {
    GridKnnOptions o;
    o.cell = cell;
    expect_identical(knn_mean_distances(pts, 9, o), brute_force(pts, 9));
  }
}

TEST(GridKnn, GridAlignedPlaneWithTiesMatchesBruteForce) {
  // Voxel centroids of an axis-aligned floor: many equal distances (5, 7.07, 10 cm) and cell borders.
  std::vector<Eigen::Vector3f> pts;
  for (int x = 0; x < 40; ++x)
    for (int y = 0; y < 30; ++y) pts.emplace_back(0.025f + 0.05f * x, 0.025f + 0.05f * y, 0.025f);
  expect_identical(knn_mean_distances(pts, 9), brute_force(pts, 9));
  expect_identical(knn_mean_distances(pts, 9), kdtree(pts, 9));
}

TEST(GridKnn, IsolatedPointsUseShellsAndTheKdTreeFallback) {
  std::mt19937 rng(3);
  std::normal_distribution<float> g(0.f, 0.05f);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 400; ++i) pts.emplace_back(g(rng), g(rng), 2.f + g(rng));
  pts.emplace_back(1.f, 0.f, 2.f);   // 1 m away: shell search
  pts.emplace_back(-6.f, 4.f, 9.f);  // far away: beyond max_shell with a small limit
  pts.emplace_back(1.f, 0.f, 2.f);   // a duplicate of the first isolated point
  GridKnnOptions o;
  o.max_shell = 8;
  GridKnnStats st;
  const auto m = knn_mean_distances(pts, 9, o, &st);
  expect_identical(m, brute_force(pts, 9));
  EXPECT_GE(st.shells, 3u);
  EXPECT_GE(st.fallback, 1u);
}

TEST(GridKnn, DuplicatesNonFiniteAndTinyClouds) {
  std::vector<Eigen::Vector3f> pts(20, Eigen::Vector3f(0.5f, 0.5f, 0.5f));
  pts.emplace_back(0.6f, 0.5f, 0.5f);
  pts.emplace_back(std::numeric_limits<float>::quiet_NaN(), 0.f, 1.f);
  GridKnnStats st;
  const auto m = knn_mean_distances(pts, 9, {}, &st);
  EXPECT_EQ(st.non_finite, 1u);
  EXPECT_TRUE(std::isinf(m[21]));
  for (int i = 0; i < 20; ++i) EXPECT_EQ(m[i], 0.f);  // ≥ 9 duplicates at distance 0
  EXPECT_NEAR(m[20], 0.1f, 1e-6);
  const std::vector<Eigen::Vector3f> two{{0, 0, 1}, {0, 0, 1.5f}};
  const auto m2 = knn_mean_distances(two, 9);
  EXPECT_NEAR(m2[0], 0.5f, 1e-6);
  EXPECT_TRUE(knn_mean_distances({}, 9).empty());
}

TEST(GridKnn, HugeExtentGrowsTheCell) {
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 50; ++i) pts.emplace_back(0.01f * i, 0.f, 0.f);
  for (int i = 0; i < 50; ++i) pts.emplace_back(1000.f + 0.01f * i, 500.f, -300.f);
  GridKnnStats st;
  const auto m = knn_mean_distances(pts, 9, {}, &st);
  EXPECT_GT(st.cell, 0.1);
  EXPECT_LE(st.cells, std::size_t(1) << 22);
  expect_identical(m, brute_force(pts, 9));
}

// The bench's 848×480 room frame, voxel-filtered at 5 cm.
std::vector<Eigen::Vector3f> room_frame_voxels() {
  const sim::DepthFrame f = sim::render_depth(sim::furnished_room(), sim::d455_bench_pose());
  DepthImage d(f.width, f.height, 1);
  d.data = f.depth;
  Eigen::Matrix3d K;
  K << f.camera.fx, 0, f.camera.cx, 0, f.camera.fy, f.camera.cy, 0, 0, 1;
  return voxel_filter(depth_to_points(d, K).points);
}

TEST(GridKnn, OutlierFilterOnTheRoomFrameEqualsTheKdTreeVersion) {
  std::vector<Eigen::Vector3f> vox = room_frame_voxels();
  // Add measured-like noise: flying pixels in front of the surfaces.
  std::mt19937 rng(5);
  std::uniform_int_distribution<std::size_t> pick(0, vox.size() - 1);
  for (int i = 0; i < 200; ++i) vox.push_back(vox[pick(rng)] * 0.8f);
  const auto grid = knn_mean_distances(vox, 9);
  const auto tree = kdtree(vox, 9);
  expect_identical(grid, tree);
  // And the kept set is the one the KD-tree statistic gives.
  const auto keep = statistical_outlier_inliers(vox);
  double s = 0, s2 = 0;
  for (float v : tree) s += v, s2 += double(v) * v;
  const double n = double(tree.size()), mean = s / n;
  const double thr = mean + 0.5 * std::sqrt(std::max(0.0, s2 / n - mean * mean) * n / (n - 1));
  std::vector<std::uint32_t> ref;
  for (std::uint32_t i = 0; i < tree.size(); ++i)
    if (tree[i] <= thr) ref.push_back(i);
  EXPECT_EQ(keep, ref);
}

TEST(GridKnn, ThreadsGiveBitIdenticalResults) {
  // The room frame (cells of every occupancy) plus isolated points that take the shell and KD-tree
  // paths in different slices: every thread count gives the single-threaded bits, stats included.
  std::vector<Eigen::Vector3f> vox = room_frame_voxels();
  std::mt19937 rng(11);
  std::uniform_int_distribution<std::size_t> pick(0, vox.size() - 1);
  for (int i = 0; i < 100; ++i) vox.push_back(vox[pick(rng)] * 0.7f);
  vox.emplace_back(20.f, 20.f, 20.f);
  vox.emplace_back(std::numeric_limits<float>::quiet_NaN(), 0.f, 1.f);
  GridKnnOptions o;
  o.max_shell = 8;
  GridKnnStats s1;
  const auto one = knn_mean_distances(vox, 9, o, &s1);
  EXPECT_EQ(s1.threads, 1);
  EXPECT_GE(s1.fallback, 1u);
  for (int t : {2, 3, 7}) {
    o.threads = t;
    GridKnnStats st;
    const auto many = knn_mean_distances(vox, 9, o, &st);
    EXPECT_EQ(st.threads, t);
    expect_identical(many, one);
    EXPECT_EQ(st.general, s1.general);
    EXPECT_EQ(st.shells, s1.shells);
    EXPECT_EQ(st.fallback, s1.fallback);
  }
  // And the branch-free selection is the KD-tree's answer (the NaN, last, is nobody's neighbour;
  // nanoflann itself cannot hold it).
  EXPECT_TRUE(std::isinf(one.back()));
  vox.pop_back();
  expect_identical(std::vector<float>(one.begin(), one.end() - 1), kdtree(vox, 9));
}

TEST(GridKnn, OtherNeighbourCountsMatchBruteForce) {
  // k = 9 has its own register instance of the selection; other k take the generic one.
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  std::vector<Eigen::Vector3f> pts(1200);
  for (auto& p : pts) p = Eigen::Vector3f(u(rng), u(rng), 0.2f * u(rng));
  for (int k : {1, 4, 15, 30}) expect_identical(knn_mean_distances(pts, k), brute_force(pts, k));
}

}  // namespace
}  // namespace edgescene::sensor::cloud
