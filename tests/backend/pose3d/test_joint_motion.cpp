#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <random>

#include "backend/pose3d/joint_motion.hpp"

namespace edgescene::pose3d {
namespace {

Matrix6d random_spd(std::mt19937& rng) {
  std::normal_distribution<double> g;
  Matrix6d A;
  for (int i = 0; i < 36; ++i) A(i) = g(rng);
  return A * A.transpose() * 0.01 + Matrix6d::Identity() * 1e-3;
}

// The position block alone (the skeleton prior's) is the full propagation's, bit for bit.
TEST(JointMotion, PositionCovarianceIsTheFullPropagationsBlockBitForBit) {
  std::mt19937 rng(7);
  for (int k = 0; k < 50; ++k) {
    const Matrix6d P = random_spd(rng);
    const double dt = 0.001 + 0.02 * k, q = 0.1 + 0.4 * k;
    const Eigen::Matrix3d full = propagate_motion(P, dt, q).topLeftCorner<3, 3>();
    const Eigen::Matrix3d block = propagate_position_covariance(P, dt, q);
    for (int i = 0; i < 9; ++i) EXPECT_EQ(block(i), full(i)) << "k " << k << " entry " << i;
  }
}

// Propagation is a semigroup: two steps of a and b equal one step of a + b (the closed-form Q is exact).
TEST(JointMotion, PropagationOverTwoStepsEqualsOneStep) {
  std::mt19937 rng(3);
  for (int k = 0; k < 20; ++k) {
    const Matrix6d P = random_spd(rng);
    const double a = 0.01 + 0.05 * k / 20.0, b = 0.033, q = 0.5 + 0.3 * k;
    const Matrix6d two = propagate_motion(propagate_motion(P, a, q), b, q);
    const Matrix6d one = propagate_motion(P, a + b, q);
    EXPECT_LT((two - one).norm(), 1e-12 * (1 + one.norm()));
  }
  // Against the textbook form F P Fᵀ + Q.
  const Matrix6d P = random_spd(rng);
  const double dt = 0.04, q = 3;
  Matrix6d F = Matrix6d::Identity();
  F.topRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * dt;
  Matrix6d Q = Matrix6d::Zero();
  for (int i = 0; i < 3; ++i) {
    Q(i, i) = q * q * dt * dt * dt / 3;
    Q(i, i + 3) = Q(i + 3, i) = q * q * dt * dt / 2;
    Q(i + 3, i + 3) = q * q * dt;
  }
  EXPECT_LT((propagate_motion(P, dt, q) - (F * P * F.transpose() + Q)).norm(), 1e-14);
  // The velocity drifts by σ = q over one second from a known state.
  const Matrix6d P1 = propagate_motion(Matrix6d::Zero(), 1.0, 2.0);
  EXPECT_NEAR(std::sqrt(P1(3, 3)), 2.0, 1e-12);
  EXPECT_NEAR(P1(0, 0), 4.0 / 3.0, 1e-12);
}

// Conditioning on the position's posterior gives exactly the 6-D Kalman update with H = [I 0] when that
// posterior is the standard one: the velocity moves through the position–velocity covariance.
TEST(JointMotion, ConditioningOnThePositionEqualsTheFullKalmanUpdate) {
  std::mt19937 rng(5);
  std::normal_distribution<double> g;
  for (int k = 0; k < 50; ++k) {
    const Matrix6d P = random_spd(rng);
    Eigen::Matrix<double, 6, 1> x;
    for (int i = 0; i < 6; ++i) x(i) = g(rng);
    Eigen::Matrix3d B;
    for (int i = 0; i < 9; ++i) B(i) = g(rng);
    const Eigen::Matrix3d R = B * B.transpose() * 0.02 + Eigen::Matrix3d::Identity() * 1e-3;
    const Eigen::Vector3d z(g(rng), g(rng), g(rng));
    // Reference: K = P Hᵀ (H P Hᵀ + R)⁻¹.
    Eigen::Matrix<double, 3, 6> H = Eigen::Matrix<double, 3, 6>::Zero();
    H.leftCols<3>().setIdentity();
    const Eigen::Matrix<double, 6, 3> K = P * H.transpose() * (H * P * H.transpose() + R).inverse();
    const Eigen::Matrix<double, 6, 1> x_ref = x + K * (z - H * x);
    const Matrix6d P_ref = (Matrix6d::Identity() - K * H) * P;
    // Ours: the position posterior first (what the skeleton model computes), then the conditioning.
    const Eigen::Matrix3d post = fused_position_covariance(P.topLeftCorner<3, 3>(), R);
    const Eigen::Vector3d p_post = post * (R.inverse() * z + P.topLeftCorner<3, 3>().inverse() * x.head<3>());
    Eigen::Vector3d v = x.tail<3>();
    Matrix6d Pn = P;
    condition_on_position(x.head<3>(), v, Pn, p_post, post);
    EXPECT_LT((p_post - x_ref.head<3>()).norm(), 1e-9);
    EXPECT_LT((v - x_ref.tail<3>()).norm(), 1e-9);
    EXPECT_LT((Pn - P_ref).norm(), 1e-9 * (1 + P_ref.norm()));
    EXPECT_TRUE((Pn - Pn.transpose()).norm() < 1e-12);
    EXPECT_EQ(Eigen::LLT<Matrix6d>(Pn).info(), Eigen::Success) << "stays positive definite";
  }
}

}  // namespace
}  // namespace edgescene::pose3d
