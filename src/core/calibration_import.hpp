#pragma once
// Importers for the calibration formats of the data sets in shared/data (see docs/rig-format.md).
//
// Every importer returns a Rig in the project's conventions: metres, T_world_camera = camera → world
// (the data sets all give world → camera and are inverted here). Rotations are checked to be
// orthonormal to 1e-4 and projected onto the nearest rotation (the files give them to 6–10 digits).
// Errors throw std::runtime_error naming the file, the camera and the problem.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "core/rig.hpp"

namespace edgescene {

/// 4D Association `calibration.json` (shelf-dev): {"0": {K: 9, RT: 12 (world → camera, m), imgSize}, …}.
/// Cameras in the file's key order; no distortion (the images are undistorted).
Rig import_4da(const std::filesystem::path& path);

struct VoxelPoseOptions {
  /// The file carries no image size; VoxelPose takes it from its config (ORI_IMAGE_WIDTH/HEIGHT).
  /// Default: Shelf's 1032×776 (VoxelPose configs/shelf, equal to 4DA's imgSize).
  Eigen::Vector2i image_size{1032, 776};
};

/// VoxelPose `calibration_*.json`: {"0": {R, T (camera centre, mm), fx, fy, cx, cy, k (3), p (2)}, …}
/// with x_cam = R·(X − T). T is divided by 1000 (mm → m).
Rig import_voxelpose(const std::filesystem::path& path, const VoxelPoseOptions& options = {});

/// Pose2Sim calibration TOML: [cam_XX] name, size [W, H], matrix, distortions [k1 k2 p1 p2],
/// rotation (Rodrigues, world → camera), translation (m). [metadata] and non-table keys are skipped.
Rig import_pose2sim(const std::filesystem::path& path);

struct QualisysOptions {
  /// QTM's sub-pixels per image pixel in focalLength* and centerPoint* (Pose2Sim's read_qca: 64).
  double subpixels = 64;
  /// Factor from QTM's distortion coefficients to OpenCV's k1 k2 p1 p2 k3. Default 1/64, as Pose2Sim's
  /// read_qca (its Calib_qualisys.toml of the same cameras); docs/cameras.md gives the reprojection check.
  double distortion_scale = 1.0 / 64;
};

/// Qualisys Track Manager `.qca.txt` (XML): <calibration><cameras><camera serial=…> with <fov_video>
/// (the video's pixel window on the sensor), <intrinsic> (sub-pixel units) and <transform> (camera pose
/// in the world, mm). Only video cameras (model "none" or a "… Video" model) are kept, in file order;
/// viewrotation must be 0. Camera ids are the serials.
Rig import_qualisys(const std::filesystem::path& path, const QualisysOptions& options = {});

struct PanopticOptions {
  /// Camera types to keep ("hd", "vga", "kinect-color"). Default: the 31 HD cameras (what the
  /// VoxelPose protocol and our fixtures use).
  std::vector<std::string> types{"hd"};
  /// If not empty: keep exactly these camera names, in this order, whatever their type (e.g.
  /// VoxelPose's 00_03 00_06 00_12 00_13 00_23); a missing name is an error.
  std::vector<std::string> names;
  /// Convert Panoptic's world (centimetres, y down) to the project's world (metres, z up) by
  /// panoptic_to_world(). Default true: downstream code assumes z up. False keeps the raw world
  /// (centimetres, y down) and is meant for checks against the raw numbers only.
  bool to_z_up_metres = true;
};

/// CMU Panoptic `calibration_<seq>.json`: {"cameras": [{name, type, resolution, K, distCoef (5),
/// R, t (cm)}, …]}, world → camera.
Rig import_panoptic(const std::filesystem::path& path, const PanopticOptions& options = {});

/// Axis change Panoptic → project world: X_world = A · X_panoptic with A = [1 0 0; 0 0 1; 0 −1 0]
/// (x stays, new y = old z, new z = −old y = up). det A = +1. The same as VoxelPose's panoptic.py
/// (row vectors times M = Aᵀ).
Eigen::Matrix3d panoptic_axes_to_z_up();

/// A Panoptic world point (cm, y down) in the project's world (m, z up): A · X / 100.
Eigen::Vector3d panoptic_to_world(const Eigen::Vector3d& X_panoptic_cm);

}  // namespace edgescene
