#include "core/camera.hpp"

#include <Eigen/LU>
#include <cmath>

namespace edgescene {

Eigen::Vector2d Distortion::distort(const Eigen::Vector2d& xn) const {
  if (is_zero()) return xn;
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x), y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
}

Eigen::Matrix2d Distortion::jacobian(const Eigen::Vector2d& xn) const {
  if (is_zero()) return Eigen::Matrix2d::Identity();
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double dradial_dr2 = k1 + r2 * (2 * k2 + 3 * r2 * k3);
  Eigen::Matrix2d J;
  J(0, 0) = radial + x * dradial_dr2 * 2 * x + 2 * p1 * y + p2 * 6 * x;
  J(0, 1) = x * dradial_dr2 * 2 * y + 2 * p1 * x + p2 * 2 * y;
  J(1, 0) = y * dradial_dr2 * 2 * x + p1 * 2 * x + 2 * p2 * y;
  J(1, 1) = radial + y * dradial_dr2 * 2 * y + p1 * 6 * y + 2 * p2 * x;
  return J;
}

Eigen::Vector2d Distortion::undistort(const Eigen::Vector2d& xd) const { return undistort(xd, nullptr); }

Eigen::Vector2d Distortion::undistort(const Eigen::Vector2d& xd, Eigen::Matrix2d* jacobian_out) const {
  if (is_zero()) {
    if (jacobian_out) jacobian_out->setIdentity();
    return xd;
  }
  // Gauss–Newton on distort(x) = xd, started from the first-order radial inverse; converges in two
  // steps for real lenses, unlike OpenCV's fixed-point iteration, which can stall at strong
  // distortion. Quadratic convergence: once a step is below 1e-8 (normalised; ~1e-5 px) the error
  // left is ~1e-16, so it stops there.
  const double r2 = xd.squaredNorm();
  Eigen::Vector2d x = xd / (1 + r2 * (k1 + r2 * (k2 + r2 * k3)));
  Eigen::Matrix2d J = jacobian(x);
  for (int it = 0; it < 20; ++it) {
    const Eigen::Vector2d r = distort(x) - xd;
    if (r.squaredNorm() < 1e-20) break;
    const Eigen::Vector2d dx = J.inverse() * r;
    x -= dx;
    if (dx.squaredNorm() < 1e-16) break;
    J = jacobian(x);
  }
  // The Jacobian of the last step, at most 1e-8 away from the solution: exact enough for covariances.
  if (jacobian_out) *jacobian_out = J;
  return x;
}

Camera::Camera(std::string id_, CameraKind kind_, Eigen::Vector2i size, const Eigen::Matrix3d& K,
               const Distortion& dist, const Eigen::Isometry3d& T_world_camera)
    : id(std::move(id_)), kind(kind_), image_size(size), distortion(dist) {
  set_K(K);
  set_T_world_camera(T_world_camera);
}

void Camera::set_K(const Eigen::Matrix3d& K) {
  K_ = K;
  K_inv_ = K.inverse();
}

void Camera::set_T_world_camera(const Eigen::Isometry3d& T) {
  T_world_camera_ = T;
  R_cw_ = T.linear().transpose();
  t_cw_ = -R_cw_ * T.translation();
}

Eigen::Matrix<double, 3, 4> Camera::P_normalized() const {
  Eigen::Matrix<double, 3, 4> P;
  P.leftCols<3>() = R_cw_;
  P.col(3) = t_cw_;
  return P;
}

Eigen::Vector2d Camera::project_camera(const Eigen::Vector3d& X_cam) const {
  return denormalize(X_cam.head<2>() / X_cam.z());
}

std::optional<Eigen::Vector2d> Camera::project(const Eigen::Vector3d& X_world, double min_depth) const {
  const Eigen::Vector3d Xc = to_camera(X_world);
  if (!(Xc.z() >= min_depth)) return std::nullopt;
  return project_camera(Xc);
}

Eigen::Matrix<double, 2, 3> Camera::projection_jacobian(const Eigen::Vector3d& X_world) const {
  Eigen::Matrix<double, 2, 3> J;
  project_camera(to_camera(X_world), &J);
  return J;
}

Eigen::Vector2d Camera::project_camera(const Eigen::Vector3d& Xc, Eigen::Matrix<double, 2, 3>* J) const {
  const double iz = 1.0 / Xc.z();
  const Eigen::Vector2d xn = Xc.head<2>() * iz;
  Eigen::Matrix<double, 2, 3> dxn_dXc;
  dxn_dXc << iz, 0, -xn.x() * iz, 0, iz, -xn.y() * iz;
  *J = K_.topLeftCorner<2, 2>() * distortion.jacobian(xn) * dxn_dXc * R_cw_;
  return denormalize(xn);
}

Eigen::Vector2d Camera::normalize(const Eigen::Vector2d& px) const {
  const Eigen::Vector3d h = K_inv_ * Eigen::Vector3d(px.x(), px.y(), 1.0);
  return distortion.undistort(h.head<2>() / h.z());
}

Eigen::Vector2d Camera::denormalize(const Eigen::Vector2d& xn) const {
  const Eigen::Vector2d xd = distortion.distort(xn);
  return (K_ * Eigen::Vector3d(xd.x(), xd.y(), 1.0)).head<2>();
}

Eigen::Matrix2d Camera::normalize_jacobian(const Eigen::Vector2d& px) const {
  Eigen::Matrix2d J;
  normalize(px, &J);
  return J;
}

Eigen::Vector2d Camera::normalize(const Eigen::Vector2d& px, Eigen::Matrix2d* jacobian) const {
  const Eigen::Vector3d h = K_inv_ * Eigen::Vector3d(px.x(), px.y(), 1.0);
  Eigen::Matrix2d Jd;
  const Eigen::Vector2d xn = distortion.undistort(h.head<2>() / h.z(), &Jd);
  *jacobian = (K_.topLeftCorner<2, 2>() * Jd).inverse();
  return xn;
}

Eigen::Vector3d Camera::back_project(const Eigen::Vector2d& px, double z) const {
  const Eigen::Vector2d xn = normalize(px);
  return to_world(Eigen::Vector3d(xn.x() * z, xn.y() * z, z));
}

}  // namespace edgescene
