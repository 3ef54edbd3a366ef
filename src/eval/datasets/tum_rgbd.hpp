#pragma once
// RGB-D sequences in the TUM RGB-D benchmark layout (Sturm et al. 2012, the format of its
// `rgbd_dataset_*` folders): rgb.txt and depth.txt list "timestamp file" per frame (s, '#' comments),
// groundtruth.txt (optional) "timestamp tx ty tz qx qy qz qw" camera → world. Colour and depth are
// associated by nearest timestamp as the benchmark's associate.py does (|Δt| ≤ 20 ms), and each frame's
// pose is interpolated at its colour stamp between the ground-truth samples around it.
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <vector>

#include "eval/datasets/rgbd_sequence.hpp"

namespace edgescene::eval {

struct TumFrame {
  double stamp = 0;  ///< s, the colour image's timestamp
  std::filesystem::path rgb, depth;
  std::optional<Eigen::Isometry3d> T_world_camera;  ///< nullopt: no ground truth within max_pose_gap
};

struct TumSequence {
  std::filesystem::path dir;
  RgbdIntrinsics
      intrinsics;  ///< DIR/intrinsics.txt ("fx fy cx cy depth_scale") or TUM's default 525 / 319.5 / 239.5, 1/5000
  std::vector<TumFrame> frames;
  std::size_t unmatched_rgb = 0;  ///< colour images without a depth image within max_association_dt (skipped)
};

struct TumOptions {
  double max_association_dt = 0.02;  ///< s; associate.py's default max_difference
  double max_pose_gap = 0.1;         ///< s; no pose when the ground-truth samples around a frame are farther apart
};

/// True when DIR has rgb.txt and depth.txt.
bool is_tum_rgbd(const std::filesystem::path& dir);
/// Throws std::runtime_error naming the file and line on malformed lists or ground truth.
TumSequence open_tum_rgbd(const std::filesystem::path& dir, const TumOptions& options = {});

/// The same frames as a posed RgbdSequence (depth files and poses of the frames that have one), for
/// calibrate_floor and the other slambook-layout tools. Empty poses when any frame lacks one.
RgbdSequence as_rgbd_sequence(const TumSequence& tum);

}  // namespace edgescene::eval
