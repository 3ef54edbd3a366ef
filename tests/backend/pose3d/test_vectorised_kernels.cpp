// The batched kernels of the pose backend agree bit for bit with the one-at-a-time forms they
// replace: the Gauss–Newton terms (normal_equations.hpp), the joint projection of the feedback
// (joint_projection.hpp) and the keypoint normalisation (keypoint_undistortion.hpp).
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <random>

#include "backend/pose3d/joint_projection.hpp"
#include "backend/pose3d/keypoint_undistortion.hpp"
#include "backend/pose3d/normal_equations.hpp"
#include "fixtures.hpp"

namespace edgescene::pose3d {
namespace {

Rig distorted_ring(int n) {
  Rig rig = test::ring_rig(n);
  for (int i = 0; i < n; ++i)
    if (i % 3) rig.cameras[i].distortion = Distortion{-0.1 - 0.01 * i, 0.02, 0.001 * i, -0.0005, 0.003};
  return rig;
}

TEST(VectorisedKernels, NormalEquationsAndDltMatchTheOneViewFormBitForBit) {
  const Rig rig = distorted_ring(23);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<JointObservation> obs;
    const int n = 2 + trial % 22;
    for (int i = 0; i < n; ++i) {
      Eigen::Matrix2d A;
      A << u(rng), u(rng), u(rng), u(rng);
      const Eigen::Matrix2d cov = A * A.transpose() * 1e-5 + Eigen::Matrix2d::Identity() * 1e-6;
      obs.push_back(
          make_observation(&rig.cameras[i], Eigen::Vector2d(0.3 * u(rng), 0.3 * u(rng)), cov, 0.5 + 0.5 * u(rng)));
    }
    std::vector<char> use(obs.size(), 1);
    if (trial % 4 == 1) use[trial % n] = 0;
    // Points inside the ring, and now and then one behind some cameras.
    const Eigen::Vector3d X(u(rng), u(rng), 1 + u(rng) + (trial % 17 == 0 ? 9 : 0));
    ViewArrays arrays;
    ASSERT_TRUE(arrays.assign(obs));
    for (double inv_c2 : {0.0, 1.0 / (2.385 * 2.385)}) {
      const NormalEquations a = normal_equations(arrays, use.data(), X, inv_c2);
      const NormalEquations b = normal_equations_reference(obs, use.data(), X, inv_c2);
      for (int k = 0; k < 9; ++k) EXPECT_EQ(a.H(k), b.H(k)) << trial;
      for (int k = 0; k < 3; ++k) EXPECT_EQ(a.g[k], b.g[k]) << trial;
      EXPECT_EQ(a.sum, b.sum);
      EXPECT_EQ(a.wsum, b.wsum);
    }
    Eigen::Matrix3d AtA_a, AtA_b;
    Eigen::Vector3d Atb_a, Atb_b;
    EXPECT_EQ(dlt_normal_equations(arrays, use.data(), &AtA_a, &Atb_a),
              dlt_normal_equations_reference(obs, use.data(), &AtA_b, &Atb_b));
    for (int k = 0; k < 9; ++k) EXPECT_EQ(AtA_a(k), AtA_b(k)) << trial;
    for (int k = 0; k < 3; ++k) EXPECT_EQ(Atb_a[k], Atb_b[k]) << trial;
  }
}

TEST(VectorisedKernels, ViewArraysRefuseMoreViewsThanTheyHold) {
  const Rig rig = test::ring_rig(1);
  std::vector<JointObservation> obs(
      ViewArrays::kMaxViews + 1,
      make_observation(&rig.cameras[0], Eigen::Vector2d::Zero(), Eigen::Matrix2d::Identity(), 1));
  ViewArrays arrays;
  EXPECT_FALSE(arrays.assign(obs));
  obs.pop_back();
  EXPECT_TRUE(arrays.assign(obs));
}

TEST(VectorisedKernels, JointProjectionMatchesProjectCameraBitForBit) {
  const Rig rig = distorted_ring(6);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 100; ++trial) {
    Person3D p = test::standing_person(u(rng), u(rng), 3 * u(rng));
    for (Joint3D& j : p.joints) {
      Eigen::Matrix3d A;
      for (int k = 0; k < 9; ++k) A(k) = u(rng);
      j.cov = A * A.transpose() * 1e-3;
    }
    for (const Camera& cam : rig.cameras) {
      ProjectedJoints proj;
      project_joints(ProjectionConstants(cam), JointArrays(p.joints), &proj);
      for (int j = 0; j < kNumJoints; ++j) {
        const Eigen::Vector3d Xc = cam.to_camera(p.joints[j].pos);
        ASSERT_GT(Xc.z(), 0);
        Eigen::Matrix<double, 2, 3> J;
        const Eigen::Vector2d px = cam.project_camera(Xc, &J);
        const Eigen::Matrix2d cov = J * p.joints[j].cov * J.transpose();
        EXPECT_EQ(proj.z[j], Xc.z());
        EXPECT_EQ(proj.u[j], px.x());
        EXPECT_EQ(proj.v[j], px.y());
        EXPECT_EQ(proj.c00[j], cov(0, 0));
        EXPECT_EQ(proj.c01[j], cov(0, 1));
        EXPECT_EQ(proj.c10[j], cov(1, 0));
        EXPECT_EQ(proj.c11[j], cov(1, 1));
      }
    }
  }
}

TEST(VectorisedKernels, KeypointNormalisationMatchesCameraNormalizeBitForBit) {
  Rig rig = distorted_ring(7);
  rig.cameras[1].distortion = Distortion{-0.45, 0.3, 0.002, -0.001, -0.1};  // strong: more iterations
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    for (const Camera& cam : rig.cameras) {
      KeypointBatch batch;
      for (int j = 0; j < kNumJoints; ++j) {
        batch.use[j] = (j + trial) % 5 != 0;
        batch.u[j] = cam.image_size.x() * (1.2 * u(rng) - 0.1);  // a little outside the image too
        batch.v[j] = cam.image_size.y() * (1.2 * u(rng) - 0.1);
      }
      normalize_keypoints(cam, cam.K().inverse(), &batch);
      for (int j = 0; j < kNumJoints; ++j) {
        if (!batch.use[j]) continue;
        Eigen::Matrix2d J;
        const Eigen::Vector2d xn = cam.normalize(Eigen::Vector2d(batch.u[j], batch.v[j]), &J);
        EXPECT_EQ(batch.x[j], xn.x());
        EXPECT_EQ(batch.y[j], xn.y());
        EXPECT_EQ(batch.j00[j], J(0, 0));
        EXPECT_EQ(batch.j01[j], J(0, 1));
        EXPECT_EQ(batch.j10[j], J(1, 0));
        EXPECT_EQ(batch.j11[j], J(1, 1));
      }
    }
  }
}

}  // namespace
}  // namespace edgescene::pose3d
