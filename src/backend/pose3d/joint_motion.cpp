#include "backend/pose3d/joint_motion.hpp"

#include <Eigen/LU>

namespace edgescene::pose3d {

Matrix6d propagate_motion(const Matrix6d& P, double dt, double q) {
  // F P Fᵀ + Q by blocks (F = [I dt·I; 0 I]): a third of the 6×6 products, called twice per joint and frame.
  const double s = q * q;
  const Eigen::Matrix3d Ppp = P.topLeftCorner<3, 3>(), Ppv = P.topRightCorner<3, 3>(),
                        Pvv = P.bottomRightCorner<3, 3>();
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d pv = Ppv + dt * Pvv + I * (s * dt * dt / 2);
  Matrix6d out;
  out.topLeftCorner<3, 3>() = Ppp + dt * (Ppv + Ppv.transpose()) + (dt * dt) * Pvv + I * (s * dt * dt * dt / 3);
  out.topRightCorner<3, 3>() = pv;
  out.bottomLeftCorner<3, 3>() = pv.transpose();
  out.bottomRightCorner<3, 3>() = Pvv + I * (s * dt);
  return out;
}

Eigen::Matrix3d propagate_position_covariance(const Matrix6d& P, double dt, double q) {
  const double s = q * q;
  const Eigen::Matrix3d Ppp = P.topLeftCorner<3, 3>(), Ppv = P.topRightCorner<3, 3>(),
                        Pvv = P.bottomRightCorner<3, 3>();
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  return Ppp + dt * (Ppv + Ppv.transpose()) + (dt * dt) * Pvv + I * (s * dt * dt * dt / 3);
}

Matrix6d initial_motion(const Eigen::Matrix3d& position_cov, double velocity_sigma) {
  Matrix6d P = Matrix6d::Zero();
  P.topLeftCorner<3, 3>() = position_cov;
  P.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * (velocity_sigma * velocity_sigma);
  return P;
}

Eigen::Matrix3d fused_position_covariance(const Eigen::Matrix3d& predicted, const Eigen::Matrix3d& measured) {
  return (measured.inverse() + predicted.inverse()).inverse();
}

void condition_on_position(const Eigen::Vector3d& p_pred, Eigen::Vector3d& v, Matrix6d& P,
                           const Eigen::Vector3d& p_post, const Eigen::Matrix3d& cov_post) {
  // v | p ~ N(v + A (p − p_pred), Pvv − A Ppv) with A = Pvp Ppp⁻¹; averaging over p ~ N(p_post, cov_post).
  const Eigen::Matrix3d A = P.bottomLeftCorner<3, 3>() * P.topLeftCorner<3, 3>().inverse();
  v += A * (p_post - p_pred);
  const Eigen::Matrix3d Pvv = P.bottomRightCorner<3, 3>() - A * P.topRightCorner<3, 3>() + A * cov_post * A.transpose();
  const Eigen::Matrix3d Pvp = A * cov_post;
  P.topLeftCorner<3, 3>() = cov_post;
  P.bottomLeftCorner<3, 3>() = Pvp;
  P.topRightCorner<3, 3>() = Pvp.transpose();
  P.bottomRightCorner<3, 3>() = 0.5 * (Pvv + Pvv.transpose());
}

}  // namespace edgescene::pose3d
