#pragma once
// Posed RGB-D sequences in the slambook2 layout (shared/data/rgbd: ICL-NUIM and Kinect frames):
// depth/<i>.png (16-bit PNG) or depth/<i>.pgm (16-bit binary PGM, big-endian), and pose.txt with one
// "tx ty tz qx qy qz qw" line per frame, each T_world_camera (camera → world).
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace edgescene::eval {

struct RgbdIntrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double depth_scale = 0.001;  ///< raw depth value × depth_scale = metres along the optical axis
};

struct DepthImage {
  int width = 0, height = 0;
  std::vector<std::uint16_t> raw;  ///< row-major, 0 = no measurement
};

struct RgbdSequence {
  std::string name;
  std::filesystem::path dir;
  RgbdIntrinsics intrinsics;
  std::vector<std::filesystem::path> depth_files;
  std::vector<Eigen::Isometry3d> T_world_camera;  ///< one per depth file (empty: no pose.txt, RgbdPoses::kOptional)
};

/// 16-bit grayscale PNG (libpng) or binary PGM (P5, maxval ≤ 65535; 16-bit samples are big-endian).
DepthImage read_depth_image(const std::filesystem::path& path);

/// "tx ty tz qx qy qz qw" lines (scalar-last quaternion), blank and '#' lines ignored.
std::vector<Eigen::Isometry3d> read_pose_file(const std::filesystem::path& path);

/// Opens DIR: depth files sorted by their numeric stem, poses from pose.txt. Intrinsics come from
/// DIR/intrinsics.txt ("fx fy cx cy depth_scale") when present, else from the known data sets
/// (docs/evaluation.md): PNG depth = ICL-NUIM (481.2, −480.0, 319.5, 239.5, 1/5000), PGM
/// depth = the slambook Kinect frames (518, 519, 325.5, 253.5, 1/1000).
/// DIR/intrinsics.txt ("fx fy cx cy depth_scale"), nullopt when the file is absent; throws when malformed.
std::optional<RgbdIntrinsics> read_intrinsics_file(const std::filesystem::path& dir);
/// With poses = kOptional a folder without pose.txt opens with T_world_camera empty (a static sensor's
/// recording); with kRequired (the default) that is an error.
enum class RgbdPoses { kRequired, kOptional };
RgbdSequence open_rgbd_sequence(const std::filesystem::path& dir, RgbdPoses poses = RgbdPoses::kRequired);

/// The world "up" direction implied by the camera poses: the image's upward direction (−v, flipped when
/// fy < 0 as in ICL-NUIM) averaged over the frames. Assumes cameras held roughly upright.
Eigen::Vector3d estimate_up(const RgbdSequence& seq);

}  // namespace edgescene::eval
