#pragma once
// Motion of one tracked joint: a Kalman filter on (position, velocity) with a constant-velocity model
// and white-noise acceleration (Bar-Shalom, "Estimation with Applications to Tracking", §6.2).
//
// Ours, not the original's. The original (docs/reference/original-system.md §4.2) takes a joint's velocity as the mean
// of its last 3 frame-to-frame differences and pulls the skeleton model towards the extrapolated position with a fixed
// σ. Both ignore how well the joint is known: a joint seen only from one side of a hall is uncertain by decimetres
// along the viewing rays and by centimetres across them. The filter carries that covariance from frame to frame, so the
// skeleton model's temporal factor weighs the prediction most where the measurement is weakest (docs/pose.md "Motion
// filter").
//
// The skeleton model is the filter's measurement update for the position (unary, bone, height and
// temporal factors together); condition_on_position() then updates the velocity through the
// position–velocity covariance, which is exact Gaussian conditioning for information on the position.
#include <Eigen/Core>

namespace edgescene::pose3d {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// Covariance of (position, velocity) after dt seconds: F P Fᵀ + Q with F = [I dt·I; 0 I] and the
/// white-noise-acceleration Q of spectral density q² (q in m/s^1.5: over one second the velocity
/// drifts by σ = q m/s).
Matrix6d propagate_motion(const Matrix6d& P, double dt, double q);
/// Its position block alone, the same bits (the skeleton prior needs no more).
Eigen::Matrix3d propagate_position_covariance(const Matrix6d& P, double dt, double q);

/// A new joint: its position covariance, velocity unknown up to an isotropic σ (m/s), uncorrelated.
Matrix6d initial_motion(const Eigen::Matrix3d& position_cov, double velocity_sigma);

/// Position covariance of a measurement (covariance `measured`) fused with the prediction
/// (`predicted`, the position block of the propagated state): (M⁻¹ + P⁻¹)⁻¹.
Eigen::Matrix3d fused_position_covariance(const Eigen::Matrix3d& predicted, const Eigen::Matrix3d& measured);

/// Conditions the predicted state (position p_pred, velocity `v`, covariance `P`, all propagated to now)
/// on the position's posterior N(p_post, cov_post): updates `v` and `P` in place.
void condition_on_position(const Eigen::Vector3d& p_pred, Eigen::Vector3d& v, Matrix6d& P,
                           const Eigen::Vector3d& p_post, const Eigen::Matrix3d& cov_post);

}  // namespace edgescene::pose3d
