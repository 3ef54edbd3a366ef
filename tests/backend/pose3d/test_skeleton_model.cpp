#include <gtest/gtest.h>

#include "backend/pose3d/skeleton_model.hpp"
#include "fixtures.hpp"

namespace edgescene::pose3d {
namespace {

TEST(SkeletonModel, PullsAnOutlierJointTowardItsBoneLength) {
  Person3D p = test::standing_person(0, 0);
  for (auto& j : p.joints) j.cov = Eigen::Matrix3d::Identity() * 0.02 * 0.02;
  const Eigen::Vector3d elbow = p.joints[kLElbow].pos;
  const Eigen::Vector3d true_wrist = elbow + (p.joints[kLWrist].pos - elbow).normalized() * 0.25;
  p.joints[kLWrist].pos = true_wrist;
  // The wrist measurement is off by 12 cm along the forearm, with a large covariance (weakly seen).
  p.joints[kLWrist].pos = elbow + (true_wrist - elbow).normalized() * 0.37;
  p.joints[kLWrist].cov = Eigen::Matrix3d::Identity() * 0.08 * 0.08;
  const double before = (p.joints[kLWrist].pos - elbow).norm();
  ASSERT_TRUE(refine_skeleton(p, nullptr));
  const double after = (p.joints[kLWrist].pos - p.joints[kLElbow].pos).norm();
  EXPECT_NEAR(before, 0.37, 1e-9);
  EXPECT_LT(std::abs(after - 0.25), 0.5 * std::abs(before - 0.25));
}

TEST(SkeletonModel, CarriesMissingJointFromTrack) {
  Person3D p = test::standing_person(0, 0);
  for (auto& j : p.joints) j.cov = Eigen::Matrix3d::Identity() * 1e-4;
  SkeletonPrior prior;
  prior.predicted = p;
  prior.age.fill(0.1);
  p.joints[kRAnkle].conf = 0;  // missed this frame
  ASSERT_TRUE(refine_skeleton(p, &prior));
  EXPECT_TRUE(p.joints[kRAnkle].valid());
  EXPECT_TRUE(p.joints[kRAnkle].carried);
  EXPECT_LT((p.joints[kRAnkle].pos - prior.predicted.joints[kRAnkle].pos).norm(), 0.05);
  // Too old: not carried.
  Person3D q = test::standing_person(0, 0);
  for (auto& j : q.joints) j.cov = Eigen::Matrix3d::Identity() * 1e-4;
  q.joints[kRAnkle].conf = 0;
  prior.age.fill(2.0);
  ASSERT_TRUE(refine_skeleton(q, &prior));
  EXPECT_FALSE(q.joints[kRAnkle].valid());
}

TEST(SkeletonModel, ConsistentPersonIsLeftAlmostUnchanged) {
  Person3D p = test::standing_person(1, 2, 0.5);
  for (auto& j : p.joints) j.cov = Eigen::Matrix3d::Identity() * 1e-4;
  const Person3D before = p;
  ASSERT_TRUE(refine_skeleton(p, nullptr));
  EXPECT_LT(p.mean_distance(before), 0.01);
}

}  // namespace
}  // namespace edgescene::pose3d

namespace edgescene::pose3d {
namespace {

TEST(SkeletonModel, TreeSolverAgreesWithCeres) {
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0, 0.04);
  for (int trial = 0; trial < 20; ++trial) {
    Person3D p = test::standing_person(0.1 * trial, 0, 0.3 * trial);
    for (auto& j : p.joints) {
      j.pos += Eigen::Vector3d(n(rng), n(rng), n(rng));
      const Eigen::Vector3d s(0.01 + std::abs(n(rng)), 0.01 + std::abs(n(rng)), 0.01 + std::abs(n(rng)));
      j.cov = s.cwiseAbs2().asDiagonal();
    }
    if (trial % 3 == 0) p.joints[kLElbow].conf = 0;       // a gap splits the tree
    if (trial % 4 == 0) p.joints[kRKnee].pos.x() += 0.3;  // a gross outlier
    SkeletonPrior prior;
    prior.predicted = test::standing_person(0.1 * trial, 0, 0.3 * trial);
    prior.age.fill(0.05);
    Person3D a = p, b = p;
    SkeletonModelOptions ceres_opts, tree_opts;
    ceres_opts.solver = SkeletonSolver::kCeres;
    ceres_opts.max_iterations = tree_opts.max_iterations = 50;
    ASSERT_TRUE(refine_skeleton(a, &prior, ceres_opts));
    ASSERT_TRUE(refine_skeleton(b, &prior, tree_opts));
    for (int j = 0; j < kNumJoints; ++j) {
      ASSERT_EQ(a.joints[j].valid(), b.joints[j].valid());
      if (a.joints[j].valid()) {
        EXPECT_LT((a.joints[j].pos - b.joints[j].pos).norm(), 2e-4) << "trial " << trial << " joint " << j;
      }
    }
  }
}

}  // namespace
}  // namespace edgescene::pose3d

namespace edgescene::pose3d {
namespace {

// An ankle seen only from far away at a low elevation: its triangulation is uncertain along the
// (nearly horizontal) viewing ray and here displaced 0.6 m along it. Ground contact pins it back.
Person3D person_with_ankle_off_along_ray(const Eigen::Vector3d& lift, Eigen::Vector3d* true_ankle) {
  Person3D p = test::standing_person(0, 0);
  for (auto& j : p.joints) j.pos += lift, j.cov = Eigen::Matrix3d::Identity() * 0.03 * 0.03;
  const Eigen::Vector3d ray = Eigen::Vector3d(0, std::cos(0.17), std::sin(0.17));  // 10° elevation
  Eigen::Matrix3d basis;
  basis.col(0) = ray;
  basis.col(1) = Eigen::Vector3d::UnitX();
  basis.col(2) = ray.cross(Eigen::Vector3d::UnitX());
  *true_ankle = p.joints[kRAnkle].pos;
  p.joints[kRAnkle].pos += 0.6 * ray;
  p.joints[kRAnkle].cov = basis * Eigen::Vector3d(0.5 * 0.5, 0.03 * 0.03, 0.03 * 0.03).asDiagonal() * basis.transpose();
  return p;
}

TEST(SkeletonModel, GroundContactPinsAnAnkleOnItsViewingRay) {
  for (SkeletonSolver solver : {SkeletonSolver::kTreeGaussNewton, SkeletonSolver::kCeres}) {
    Eigen::Vector3d truth;
    SkeletonModelOptions on, off;
    on.solver = off.solver = solver;
    on.max_iterations = off.max_iterations = 20;
    off.ground_contact = false;
    // The ankle alone (its knee unseen, so no bone): exactly the Gaussian posterior of the ray
    // measurement and the height factor (about halves the 0.6 m offset at this elevation).
    Person3D a = person_with_ankle_off_along_ray(Eigen::Vector3d::Zero(), &truth);
    a.joints[kRKnee].conf = 0;
    Person3D b = a;
    const Eigen::Matrix3d Lm = a.joints[kRAnkle].cov.inverse();
    Eigen::Matrix3d L = Lm;
    L(2, 2) += 1 / (on.ankle_height_sigma * on.ankle_height_sigma);
    Eigen::Vector3d rhs = Lm * a.joints[kRAnkle].pos;
    rhs.z() += (on.floor_z + on.ankle_height) / (on.ankle_height_sigma * on.ankle_height_sigma);
    const Eigen::Vector3d posterior = L.inverse() * rhs;
    ASSERT_NEAR(truth.z(), on.ankle_height, 0.02) << "fixture ankle height";
    ASSERT_TRUE(refine_skeleton(a, nullptr, on));
    ASSERT_TRUE(refine_skeleton(b, nullptr, off));
    EXPECT_LT((a.joints[kRAnkle].pos - posterior).norm(), 1e-4);
    EXPECT_LT((a.joints[kRAnkle].pos - truth).norm(), 0.42);
    EXPECT_NEAR((b.joints[kRAnkle].pos - truth).norm(), 0.6, 1e-6);
    // With the bones as well, ground contact still lowers the error.
    Person3D c = person_with_ankle_off_along_ray(Eigen::Vector3d::Zero(), &truth), d = c;
    ASSERT_TRUE(refine_skeleton(c, nullptr, on));
    ASSERT_TRUE(refine_skeleton(d, nullptr, off));
    EXPECT_LT((c.joints[kRAnkle].pos - truth).norm(), (d.joints[kRAnkle].pos - truth).norm() - 0.01);
  }
}

TEST(SkeletonModel, GroundContactLeavesARaisedPersonAlone) {
  // Standing 0.9 m above the floor (a platform, a stepladder): outside the gate, no height factor.
  Eigen::Vector3d truth;
  SkeletonModelOptions on, off;
  off.ground_contact = false;
  Person3D a = person_with_ankle_off_along_ray(Eigen::Vector3d(0, 0, 0.9), &truth), b = a;
  ASSERT_TRUE(refine_skeleton(a, nullptr, on));
  ASSERT_TRUE(refine_skeleton(b, nullptr, off));
  for (int j = 0; j < kNumJoints; ++j) EXPECT_EQ(a.joints[j].pos, b.joints[j].pos) << j;
}

// With the track's motion covariance the temporal factor is anisotropic: a joint poorly measured
// along x follows the prediction in x and its own measurement in y and z.
TEST(SkeletonModel, TemporalFactorTakesTheTracksMotionCovariance) {
  Person3D truth = test::standing_person(0, 0);
  Person3D measured = truth;
  for (auto& j : measured.joints) j.cov = Eigen::Matrix3d::Identity() * 1e-4;
  Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
  R.diagonal() << 0.3 * 0.3, 0.01 * 0.01, 0.01 * 0.01;
  measured.joints[kLWrist].pos += Eigen::Vector3d(0.25, 0.0, 0.0);
  measured.joints[kLWrist].cov = R;
  SkeletonPrior prior;
  prior.predicted = truth;
  prior.predicted.joints[kLWrist].pos += Eigen::Vector3d(0.0, 0.05, 0.0);  // the prediction is off in y
  for (auto& j : prior.predicted.joints) j.cov = Eigen::Matrix3d::Identity() * 0.02 * 0.02;
  prior.age.fill(1 / 30.0);
  Person3D fixed = measured, motion = measured;
  ASSERT_TRUE(refine_skeleton(fixed, &prior));
  prior.motion_covariance = true;
  ASSERT_TRUE(refine_skeleton(motion, &prior));
  const Eigen::Vector3d e_fixed = fixed.joints[kLWrist].pos - truth.joints[kLWrist].pos;
  const Eigen::Vector3d e_motion = motion.joints[kLWrist].pos - truth.joints[kLWrist].pos;
  EXPECT_LT(std::abs(e_motion.x()), 0.03) << "x from the prediction (σ 2 cm against 30 cm)";
  EXPECT_LT(std::abs(e_motion.x()), 0.5 * std::abs(e_fixed.x())) << "the fixed 8 cm σ pulls less";
  EXPECT_LT(std::abs(e_motion.y()), 0.015) << "y from the measurement (σ 1 cm against 2 cm)";
}

}  // namespace
}  // namespace edgescene::pose3d
