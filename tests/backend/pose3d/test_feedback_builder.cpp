#include <gtest/gtest.h>

#include <random>

#include "backend/pose3d/feedback_builder.hpp"
#include "fixtures.hpp"

namespace edgescene::pose3d {
namespace {

TEST(FeedbackBuilder, ProjectsJointsWithCovarianceAndFlags) {
  Rig rig = test::ring_rig(2);
  rig.cameras[0].distortion = Distortion{-0.1, 0.01, 0, 0, 0};
  Person3D p = test::standing_person(0, 0);
  p.id = 7;
  for (auto& j : p.joints) j.cov = Eigen::Matrix3d::Identity() * 0.03 * 0.03;
  // Occluded: everything below 1 m.
  auto occl = [](const Eigen::Vector3d&, const Eigen::Vector3d& X) { return X.z() < 1.0; };
  const Feedback fb = build_feedback({p}, rig.cameras[0], 42, 0.1, occl);
  EXPECT_EQ(fb.sensor_stamp, 42);
  ASSERT_EQ(fb.persons.size(), 1u);
  const FeedbackPerson& fp = fb.persons[0];
  EXPECT_EQ(fp.track_id, 7);
  for (int j = 0; j < kNumJoints; ++j) {
    ASSERT_TRUE(fp.joints[j].valid());
    EXPECT_LT((fp.joints[j].px - *rig.cameras[0].project(p.joints[j].pos)).norm(), 1e-9);
    EXPECT_EQ(fp.joints[j].occluded, p.joints[j].pos.z() < 1.0);
  }
  // Monte-Carlo check of the projected covariance of the nose.
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0, 0.03);
  Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
  const int N = 4000;
  for (int i = 0; i < N; ++i) {
    const Eigen::Vector2d d =
        *rig.cameras[0].project(p.joints[kNose].pos + Eigen::Vector3d(n(rng), n(rng), n(rng))) - fp.joints[kNose].px;
    S += d * d.transpose();
  }
  S /= N;
  EXPECT_NEAR(S(0, 0), fp.joints[kNose].cov(0, 0), 0.1 * fp.joints[kNose].cov(0, 0));
  EXPECT_NEAR(S(1, 1), fp.joints[kNose].cov(1, 1), 0.1 * fp.joints[kNose].cov(1, 1));
}

TEST(FeedbackBuilder, DropsJointsBehindOrOutside) {
  const Rig rig = test::ring_rig(2);
  Person3D behind = test::standing_person(0, 0);
  for (auto& j : behind.joints) j.pos = rig.cameras[0].to_world(Eigen::Vector3d(0, 0, -1));
  Person3D outside = test::standing_person(0, 0);
  for (auto& j : outside.joints) j.pos = rig.cameras[0].to_world(Eigen::Vector3d(10, 0, 1));
  EXPECT_TRUE(build_feedback({behind, outside}, rig.cameras[0], 0, 0.1, {}).persons.empty());
}

}  // namespace
}  // namespace edgescene::pose3d
