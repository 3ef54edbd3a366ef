// Shared checks of the rig readers and the Panoptic axis change. The format readers live in
// calibration_import_json.cpp (4DA, VoxelPose, Panoptic) and calibration_import_pose2sim.cpp.
#include "core/calibration_import.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "core/calibration_import_detail.hpp"

namespace edgescene {

Eigen::Matrix3d panoptic_axes_to_z_up() {
  Eigen::Matrix3d A;
  A << 1, 0, 0,  //
      0, 0, 1,   //
      0, -1, 0;
  return A;
}

Eigen::Vector3d panoptic_to_world(const Eigen::Vector3d& X_panoptic_cm) {
  return panoptic_axes_to_z_up() * X_panoptic_cm / 100.0;
}

namespace calib_detail {

namespace {
std::string num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}
}  // namespace

void fail(const std::string& where, const std::string& what) { throw std::runtime_error(where + ": " + what); }

std::string camera_where(const std::filesystem::path& path, const std::string& id) {
  return path.string() + ": camera '" + id + "'";
}

std::string read_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail(path.string(), "cannot open file (missing or not a file)");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path.string(), "cannot open file");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

void check_finite(double value, const std::string& where, const std::string& name) {
  if (!std::isfinite(value)) fail(where, name + " is not a finite number (" + num(value) + ")");
}

void check_K(const Eigen::Matrix3d& K, const std::string& where, const std::string& name) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      check_finite(K(r, c), where, name + "[" + std::to_string(r) + "][" + std::to_string(c) + "]");
  // Camera::denormalize() uses the first two rows only, so the last row must be exactly [0 0 1].
  if (std::abs(K(2, 0)) > 1e-12 || std::abs(K(2, 1)) > 1e-12 || std::abs(K(2, 2) - 1) > 1e-12)
    fail(where,
         name + " last row must be [0, 0, 1], got [" + num(K(2, 0)) + ", " + num(K(2, 1)) + ", " + num(K(2, 2)) + "]");
  const double det = K.determinant();
  if (!(std::abs(det) > 1e-12 * std::pow(K.norm(), 3)))
    fail(where, name + " is not invertible (det = " + num(det) + ")");
  if (!(K(0, 0) > 0) || !(K(1, 1) > 0))
    fail(where, name + " focal lengths must be positive (fx = " + num(K(0, 0)) + ", fy = " + num(K(1, 1)) + ")");
}

void check_distortion(const Distortion& d, const std::string& where) {
  const double v[5] = {d.k1, d.k2, d.p1, d.p2, d.k3};
  const char* names[5] = {"k1", "k2", "p1", "p2", "k3"};
  for (int i = 0; i < 5; ++i) check_finite(v[i], where, std::string("distortion ") + names[i]);
}

void check_image_size(const Eigen::Vector2i& size, const std::string& where, const std::string& name) {
  if (size.x() <= 0 || size.y() <= 0)
    fail(where, name + " must be positive, got [" + std::to_string(size.x()) + ", " + std::to_string(size.y()) + "]");
}

Eigen::Vector2i image_size(double w, double h, const std::string& where, const std::string& name) {
  check_finite(w, where, name + " width");
  check_finite(h, where, name + " height");
  if (w != std::round(w) || h != std::round(h))
    fail(where, name + " must be whole pixels, got [" + num(w) + ", " + num(h) + "]");
  if (w <= 0 || h <= 0 || w > 1e6 || h > 1e6)
    fail(where, name + " must be positive, got [" + num(w) + ", " + num(h) + "]");
  return {static_cast<int>(w), static_cast<int>(h)};
}

Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& R, const std::string& where, const std::string& name) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      check_finite(R(r, c), where, name + "[" + std::to_string(r) + "][" + std::to_string(c) + "]");
  const double drift = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (drift > kRotationTolerance)
    fail(where, name + " is not orthonormal: max |RᵀR − I| = " + num(drift) + " > " + num(kRotationTolerance));
  if (R.determinant() < 0) fail(where, name + " is a reflection (det = " + num(R.determinant()) + "), not a rotation");
  // Round-off only: keep R bit for bit, so that save → load → save gives the same text.
  if (drift <= 1e-14) return R;
  // Polar factor U·Vᵀ: the rotation closest to R in the Frobenius norm.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().transpose();
}

Eigen::Isometry3d rigid_transform(const Eigen::Matrix4d& T, const std::string& where, const std::string& name) {
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      check_finite(T(r, c), where, name + "[" + std::to_string(r) + "][" + std::to_string(c) + "]");
  if (T.row(3) != Eigen::RowVector4d(0, 0, 0, 1))
    fail(where, name + " last row must be [0, 0, 0, 1], got [" + num(T(3, 0)) + ", " + num(T(3, 1)) + ", " +
                    num(T(3, 2)) + ", " + num(T(3, 3)) + "]");
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = nearest_rotation(T.topLeftCorner<3, 3>(), where, name + " rotation");
  out.translation() = T.topRightCorner<3, 1>();
  return out;
}

namespace {
Camera finish(const std::string& id, CameraKind kind, const Eigen::Vector2i& size, const Eigen::Matrix3d& K,
              const Distortion& dist, const Eigen::Matrix3d& R_cw, const Eigen::Vector3d& C, const std::string& where) {
  if (id.empty()) fail(where, "empty camera id");
  check_image_size(size, where);
  check_K(K, where);
  check_distortion(dist, where);
  for (int i = 0; i < 3; ++i) check_finite(C[i], where, "translation[" + std::to_string(i) + "]");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R_cw.transpose();
  T.translation() = C;
  return Camera(id, kind, size, K, dist, T);
}
}  // namespace

Camera camera_from_world_to_camera(const std::string& id, CameraKind kind, const Eigen::Vector2i& size,
                                   const Eigen::Matrix3d& K, const Distortion& dist, const Eigen::Matrix3d& R,
                                   const Eigen::Vector3d& t, const std::string& where) {
  for (int i = 0; i < 3; ++i) check_finite(t[i], where, "translation[" + std::to_string(i) + "]");
  const Eigen::Matrix3d Ro = nearest_rotation(R, where, "rotation");
  // Centre −Rᵀt with the exact rotation, so that the camera's t_camera_world is t again.
  return finish(id, kind, size, K, dist, Ro, -Ro.transpose() * t, where);
}

Camera camera_from_center(const std::string& id, CameraKind kind, const Eigen::Vector2i& size, const Eigen::Matrix3d& K,
                          const Distortion& dist, const Eigen::Matrix3d& R, const Eigen::Vector3d& C,
                          const std::string& where) {
  return finish(id, kind, size, K, dist, nearest_rotation(R, where, "rotation"), C, where);
}

void check_rig_ids(const Rig& rig, const std::string& source) {
  if (rig.cameras.empty()) fail(source, "no cameras");
  std::set<std::string> seen;
  for (const Camera& c : rig.cameras)
    if (!seen.insert(c.id).second) fail(source, "duplicate camera id '" + c.id + "'");
}

}  // namespace calib_detail
}  // namespace edgescene
