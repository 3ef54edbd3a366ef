#pragma once
// Shared checks and builders of the rig readers (rig_io.cpp, calibration_import*.cpp). Internal:
// included only by those files.
#include <Eigen/Core>
#include <filesystem>
#include <string>

#include "core/camera.hpp"
#include "core/rig.hpp"

namespace edgescene::calib_detail {

/// Largest |RᵀR − I| accepted before a rotation is rejected (the files give 6–10 digits; 1e-4 leaves
/// room for those and still catches a wrong matrix). Smaller drift is projected away.
inline constexpr double kRotationTolerance = 1e-4;

[[noreturn]] void fail(const std::string& where, const std::string& what);
/// "<path>: camera '<id>'", the prefix of every per-camera message.
std::string camera_where(const std::filesystem::path& path, const std::string& id);
/// Whole file as text; throws "<path>: cannot open file" when absent or unreadable.
std::string read_file(const std::filesystem::path& path);

void check_finite(double value, const std::string& where, const std::string& name);
/// Finite, last row [0 0 1], positive focal lengths, invertible.
void check_K(const Eigen::Matrix3d& K, const std::string& where, const std::string& name = "K");
void check_distortion(const Distortion& d, const std::string& where);
/// Integer-valued, positive [W, H].
Eigen::Vector2i image_size(double w, double h, const std::string& where, const std::string& name = "image_size");
void check_image_size(const Eigen::Vector2i& size, const std::string& where, const std::string& name = "image_size");
/// The nearest rotation (polar factor, by SVD) of R; throws when R is off by more than
/// kRotationTolerance or is a reflection.
Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& R, const std::string& where, const std::string& name);
/// Rigid transform from a 4×4 matrix: last row [0 0 0 1], finite, rotation re-orthonormalised.
Eigen::Isometry3d rigid_transform(const Eigen::Matrix4d& T, const std::string& where, const std::string& name);

/// Camera from world → camera extrinsics x_cam = R·X + t (t kept exactly, R re-orthonormalised).
Camera camera_from_world_to_camera(const std::string& id, CameraKind kind, const Eigen::Vector2i& size,
                                   const Eigen::Matrix3d& K, const Distortion& dist, const Eigen::Matrix3d& R,
                                   const Eigen::Vector3d& t, const std::string& where);
/// Camera from x_cam = R·(X − C) (centre C kept exactly, R re-orthonormalised).
Camera camera_from_center(const std::string& id, CameraKind kind, const Eigen::Vector2i& size, const Eigen::Matrix3d& K,
                          const Distortion& dist, const Eigen::Matrix3d& R, const Eigen::Vector3d& C,
                          const std::string& where);

/// Non-empty rig with unique ids.
void check_rig_ids(const Rig& rig, const std::string& source);

}  // namespace edgescene::calib_detail
