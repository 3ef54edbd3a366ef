#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <filesystem>

#include "eval/datasets/rgbd_floor_calibration.hpp"
#include "eval/datasets/rgbd_labels.hpp"
#include "eval/datasets/rgbd_sequence.hpp"
#include "test_data.hpp"

namespace edgescene::eval {
namespace {

std::pair<double, double> depth_range(const DepthImage& d, double scale, double* valid) {
  double lo = 1e9, hi = 0;
  std::size_t n = 0;
  for (auto r : d.raw)
    if (r) {
      lo = std::min(lo, r * scale);
      hi = std::max(hi, r * scale);
      ++n;
    }
  *valid = double(n) / d.raw.size();
  return {lo, hi};
}

TEST(RgbdSequence, IclNuimFramesPosesAndCrossCheck) {
  ES_REQUIRE_DATA(dir, "rgbd/icl-nuim-slambook");
  const RgbdSequence s = open_rgbd_sequence(dir);
  ASSERT_EQ(s.depth_files.size(), 5u);
  EXPECT_EQ(s.depth_files[0].filename(), "1.png");
  EXPECT_DOUBLE_EQ(s.intrinsics.fy, -480.0);
  const DepthImage d1 = read_depth_image(s.depth_files[0]);
  ASSERT_EQ(d1.width, 640);
  ASSERT_EQ(d1.height, 480);
  double valid = 0;
  const auto [lo, hi] = depth_range(d1, s.intrinsics.depth_scale, &valid);
  EXPECT_NEAR(lo, 1.64, 0.01);  // README: 1.64–3.43 m, 100 % valid
  EXPECT_NEAR(hi, 3.43, 0.01);
  EXPECT_DOUBLE_EQ(valid, 1.0);
  EXPECT_NEAR(s.T_world_camera[0].translation().z(), -2.24935, 1e-6);
  // README cross-check: frame 1 warped into frame 5 agrees to a median of ~7 mm (T_wc reading).
  const DepthImage d5 = read_depth_image(s.depth_files[4]);
  const Eigen::Isometry3d T51 = s.T_world_camera[4].inverse() * s.T_world_camera[0];
  const auto& K = s.intrinsics;
  std::vector<double> diff;
  for (int v = 0; v < 480; v += 4)
    for (int u = 0; u < 640; u += 4) {
      const double z = d1.raw[v * 640 + u] * K.depth_scale;
      const Eigen::Vector3d p = T51 * Eigen::Vector3d((u - K.cx) * z / K.fx, (v - K.cy) * z / K.fy, z);
      const int u5 = static_cast<int>(std::lround(K.fx * p.x() / p.z() + K.cx));
      const int v5 = static_cast<int>(std::lround(K.fy * p.y() / p.z() + K.cy));
      if (p.z() <= 0 || u5 < 0 || u5 >= 640 || v5 < 0 || v5 >= 480) continue;
      const double z5 = d5.raw[v5 * 640 + u5] * K.depth_scale;
      if (z5 > 0) diff.push_back(std::abs(z5 - p.z()));
    }
  ASSERT_GT(diff.size(), 5000u);
  std::nth_element(diff.begin(), diff.begin() + diff.size() / 2, diff.end());
  EXPECT_LT(diff[diff.size() / 2], 0.015);
  // Up is +y in the ICL-NUIM world (fy < 0 flips the image's v axis).
  EXPECT_GT(estimate_up(s).y(), 0.95);
}

TEST(RgbdSequence, KinectPgmBigEndianDepth) {
  ES_REQUIRE_DATA(dir, "rgbd/kinect-slambook");
  const RgbdSequence s = open_rgbd_sequence(dir);
  ASSERT_EQ(s.depth_files.size(), 5u);
  EXPECT_DOUBLE_EQ(s.intrinsics.fx, 518.0);
  double lo_all = 1e9, hi_all = 0;
  for (const auto& f : s.depth_files) {
    const DepthImage d = read_depth_image(f);
    double valid = 0;
    const auto [lo, hi] = depth_range(d, s.intrinsics.depth_scale, &valid);
    EXPECT_GT(valid, 0.67);  // README: 68–73 % valid
    EXPECT_LT(valid, 0.74);
    lo_all = std::min(lo_all, lo);
    hi_all = std::max(hi_all, hi);
  }
  EXPECT_NEAR(lo_all, 0.71, 0.02);  // README: 0.71–9.82 m
  EXPECT_NEAR(hi_all, 9.82, 0.02);
  EXPECT_LT(estimate_up(s).y(), -0.9);  // camera y down, world ≈ first camera frame
}

TEST(RgbdSequence, GeometricLabelsFindTheFloor) {
  ES_REQUIRE_DATA(dir, "rgbd/icl-nuim-slambook");
  const RgbdSequence s = open_rgbd_sequence(dir);
  const Eigen::Vector3d up = estimate_up(s);
  const double floor_h = estimate_floor_height(s, up);
  const DepthImage d = read_depth_image(s.depth_files[0]);
  const SemanticCloud c = rgbd_semantic_cloud(d, s.intrinsics, s.T_world_camera[0], up, floor_h);
  ASSERT_TRUE(c.consistent());
  // 5 cm filtering of a 640×480 frame at 1.6–3.4 m leaves a few ten thousand points.
  EXPECT_GT(c.size(), 5000u);
  EXPECT_LT(c.size(), 100000u);
  std::size_t floor = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const auto p = c.class_probs(i);
    if (std::max_element(p.begin(), p.end()) - p.begin() == semantic::kFloor) {
      ++floor;
      const double h = up.dot(s.T_world_camera[0] * c.points[i].cast<double>());
      EXPECT_LT(std::abs(h - floor_h), 0.1);
    }
  }
  EXPECT_GT(floor, c.size() / 50);  // the living-room floor is in view
  EXPECT_THROW(open_rgbd_sequence(dir / "depth"), std::runtime_error);
}

TEST(RgbdSequence, WithoutPoseFileOnlyWhenPosesAreOptional) {
  ES_REQUIRE_DATA(dir, "rgbd/kinect-slambook");
  // A static sensor's recording: depth frames, no pose.txt.
  const std::filesystem::path tmp = ::edgescene::test::binary_dir() / "test_rgbd_no_poses";
  std::filesystem::remove_all(tmp);
  std::filesystem::create_directories(tmp / "depth");
  std::filesystem::copy_file(dir / "depth" / "1.pgm", tmp / "depth" / "1.pgm");
  EXPECT_THROW(open_rgbd_sequence(tmp), std::runtime_error);
  const RgbdSequence s = open_rgbd_sequence(tmp, RgbdPoses::kOptional);
  EXPECT_EQ(s.depth_files.size(), 1u);
  EXPECT_TRUE(s.T_world_camera.empty());
  EXPECT_THROW(calibrate_floor(s), std::invalid_argument);  // the calibration needs the poses
}

TEST(FloorCalibration, KinectFloorIsLevelAtZero) {
  ES_REQUIRE_DATA(dir, "rgbd/kinect-slambook");
  const RgbdSequence s = open_rgbd_sequence(dir);
  const FloorCalibration cal = calibrate_floor(s);
  ASSERT_TRUE(cal.refined);
  EXPECT_GT(cal.inliers, 1000u);
  EXPECT_NEAR(cal.align.linear().determinant(), 1.0, 1e-9);
  // Heights of the pooled floor band under the calibration: its median at 0 within 1 cm, and the
  // cameras (held by a person) above it.
  std::vector<double> h;
  for (std::size_t f = 0; f < s.depth_files.size(); ++f) {
    EXPECT_GT((cal.align * s.T_world_camera[f]).translation().z(), 0.5) << f;
    const DepthImage d = read_depth_image(s.depth_files[f]);
    const auto& I = s.intrinsics;
    for (int v = 0; v < d.height; v += 4)
      for (int u = 0; u < d.width; u += 4) {
        const double z = d.raw[std::size_t(v) * d.width + u] * I.depth_scale;
        if (z <= 0.3 || z >= 12) continue;
        const double wz =
            (cal.align * s.T_world_camera[f] * Eigen::Vector3d((u - I.cx) / I.fx * z, (v - I.cy) / I.fy * z, z)).z();
        if (std::abs(wz) < 0.05) h.push_back(wz);
      }
  }
  ASSERT_GT(h.size(), 1000u);
  std::nth_element(h.begin(), h.begin() + h.size() / 2, h.end());
  EXPECT_NEAR(h[h.size() / 2], 0.0, 0.01);
}

TEST(FloorCalibration, ReadsAtMostMaxFramesEvenlySpaced) {
  ES_REQUIRE_DATA(dir, "rgbd/kinect-slambook");
  RgbdSequence s = open_rgbd_sequence(dir);
  const FloorCalibration all = calibrate_floor(s);
  // The middle frames cannot be read: with 2 frames (the first and the last) they are never opened.
  for (std::size_t i = 1; i + 1 < s.depth_files.size(); ++i) s.depth_files[i] = dir / "no_such_depth.png";
  EXPECT_THROW(calibrate_floor(s, 5), std::runtime_error);
  const FloorCalibration two = calibrate_floor(s, 2);
  ASSERT_TRUE(two.refined);
  const Eigen::Vector3d up_all = all.align.linear().transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up_two = two.align.linear().transpose() * Eigen::Vector3d::UnitZ();
  EXPECT_GT(up_all.dot(up_two), std::cos(2.0 * M_PI / 180));  // the same floor within 2°
  // Each camera's height above the floor is about the same: fewer frames are a coarser estimate of the
  // same floor (measured 2.8–5.3 cm apart from the 5-frame one), not another plane.
  for (std::size_t i = 0; i < s.T_world_camera.size(); ++i) {
    const double h_all = (all.align * s.T_world_camera[i]).translation().z(),
                 h_two = (two.align * s.T_world_camera[i]).translation().z();
    EXPECT_NEAR(h_all, h_two, 0.08) << i;
  }
}

}  // namespace
}  // namespace edgescene::eval
