#include <gtest/gtest.h>

#include <array>

#include "eval/metrics/shelf_joints.hpp"

namespace edgescene::eval {
namespace {

void set(Person3D& p, int j, double x, double y, double z) {
  p.joints[j].pos = Eigen::Vector3d(x, y, z);
  p.joints[j].conf = 1;
}

// Upright, facing +y: right = forward × up = +x.
Person3D upright() {
  Person3D p;
  p.id = 3;
  set(p, kNose, 0, 0.10, 1.65);
  set(p, kLEye, -0.03, 0.08, 1.68);
  set(p, kREye, 0.03, 0.08, 1.68);
  set(p, kLEar, -0.08, 0, 1.66);
  set(p, kREar, 0.08, 0, 1.64);
  set(p, kLShoulder, -0.2, 0, 1.45);
  set(p, kRShoulder, 0.2, 0, 1.45);
  set(p, kLElbow, -0.25, 0, 1.15);
  set(p, kRElbow, 0.25, 0, 1.15);
  set(p, kLWrist, -0.25, 0, 0.9);
  set(p, kRWrist, 0.25, 0, 0.9);
  set(p, kLHip, -0.1, 0, 1.0);
  set(p, kRHip, 0.1, 0, 1.0);
  set(p, kLKnee, -0.1, 0, 0.55);
  set(p, kRKnee, 0.1, 0, 0.55);
  set(p, kLAnkle, -0.1, 0, 0.1);
  set(p, kRAnkle, 0.1, 0, 0.1);
  set(p, kNeck, 0, 0, 1.5);
  set(p, kMidHip, 0, 0, 1.0);
  return p;
}

TEST(ShelfJoints, BodyJointsFollowShelfOrder) {
  const ShelfPose s = to_shelf14(upright());
  EXPECT_EQ(s.id, 3);
  EXPECT_EQ(s.num_valid(), 14);
  EXPECT_TRUE(s.joints.col(0).isApprox(Eigen::Vector3d(0.1, 0, 0.1)));    // R-ankle
  EXPECT_TRUE(s.joints.col(3).isApprox(Eigen::Vector3d(-0.1, 0, 1.0)));   // L-hip
  EXPECT_TRUE(s.joints.col(6).isApprox(Eigen::Vector3d(0.25, 0, 0.9)));   // R-wrist
  EXPECT_TRUE(s.joints.col(9).isApprox(Eigen::Vector3d(-0.2, 0, 1.45)));  // L-shoulder
}

TEST(ShelfJoints, FourDAHeadRule) {
  const ShelfPose s = to_shelf14(upright(), HeadRule::kFourDA);
  // Shoulder centre (0, 0, 1.45), ear centre (0, 0, 1.65) → bottom (0, 0, 1.55); the face normal
  // (neck − pelvis) × (R − L) = z × x = +y is the facing direction.
  EXPECT_TRUE(s.joints.col(12).isApprox(Eigen::Vector3d(0, 0, 1.55)));
  EXPECT_TRUE(s.joints.col(13).isApprox(Eigen::Vector3d(0, 0.125, 1.695)));
}

TEST(ShelfJoints, FourDAHeadFallbacks) {
  Person3D p = upright();
  p.joints[kLEar].conf = p.joints[kREar].conf = 0;  // ears → eye centre (0, 0.08, 1.68)
  p.joints[kNeck].conf = 0;                         // neck → shoulder centre: same normal
  p.joints[kMidHip].conf = 0;                       // pelvis → hip midpoint
  ShelfPose s = to_shelf14(p);
  EXPECT_TRUE(s.joints.col(12).isApprox(Eigen::Vector3d(0, 0.04, 1.565)));
  EXPECT_TRUE(s.joints.col(13).isApprox(Eigen::Vector3d(0, 0.165, 1.71)));
  p.joints[kLEye].conf = p.joints[kREye].conf = 0;  // → nose
  s = to_shelf14(p);
  EXPECT_TRUE(s.joints.col(12).isApprox(Eigen::Vector3d(0, 0.05, 1.55)));
  p.joints[kLHip].conf = 0;  // no pelvis: bottom only
  s = to_shelf14(p);
  EXPECT_TRUE(s.valid[12]);
  EXPECT_FALSE(s.valid[13]);
  EXPECT_FALSE(s.valid[3]);
  p.joints[kLShoulder].conf = 0;  // no shoulder centre: no head at all
  s = to_shelf14(p);
  EXPECT_FALSE(s.valid[12]);
  EXPECT_FALSE(s.valid[13]);
}

TEST(ShelfJoints, VoxelPoseHeadRule) {
  const ShelfPose s = to_shelf14(upright(), HeadRule::kVoxelPose);
  const Eigen::Vector3d S(0, 0, 1.45), N(0, 0.10, 1.65), E(0, 0, 1.65);
  // bottom = 0.75·(S + 0.5·(N − S)) + 0.25·(S + E)/2 = 0.75·(0, 0.05, 1.55) + 0.25·(0, 0, 1.55).
  EXPECT_TRUE(s.joints.col(12).isApprox(Eigen::Vector3d(0, 0.0375, 1.55)));
  // top = 0.75·(S + (N − S)∘(0.75, 0.75, 1.5)) + 0.25·(1.5·E − 0.5·S)
  //     = 0.75·(0, 0.075, 1.75) + 0.25·(0, 0, 1.75).
  EXPECT_TRUE(s.joints.col(13).isApprox(Eigen::Vector3d(0, 0.05625, 1.75)));
  const HeadJoints h = voxelpose_head(S, N, E);
  EXPECT_TRUE(h.top.isApprox(s.joints.col(13)));
  Person3D p = upright();
  p.joints[kNose].conf = 0;
  EXPECT_FALSE(to_shelf14(p, HeadRule::kVoxelPose).valid[12]);
  EXPECT_STREQ(head_rule_name(HeadRule::kVoxelPose), "voxelpose");
}

TEST(ShelfJoints, MissingBodyJointLeavesSlotInvalid) {
  Person3D p = upright();
  p.joints[kRKnee].conf = 0;
  const ShelfPose s = to_shelf14(p);
  EXPECT_FALSE(s.valid[1]);
  EXPECT_EQ(s.num_valid(), 13);
}

TEST(ShelfJoints, Skel19RequiresNineteenJoints) {
  EXPECT_THROW(skel19_to_shelf14(Eigen::Matrix3Xd::Zero(3, 15)), std::invalid_argument);
  const ShelfPose s = skel19_to_shelf14(Eigen::Matrix3Xd::Zero(3, 19), std::vector<bool>(19, false));
  EXPECT_EQ(s.num_valid(), 0);
}

// 4DA's SKEL19 output scored under either rule gets the head joints ours gets from the same joints.
TEST(ShelfJoints, Skel19HeadFollowsTheChosenRule) {
  const Person3D p = upright();
  const std::array<int, 17> from = {kMidHip, kNeck, kRHip,   kLHip,   kNose,   kRShoulder, kLShoulder, kRKnee, kLKnee,
                                    kREar,   kLEar, kRElbow, kLElbow, kRAnkle, kLAnkle,    kRWrist,    kLWrist};
  Eigen::Matrix3Xd skel19 = Eigen::Matrix3Xd::Zero(3, kSkel19Joints);  // toes (17, 18) unused by Shelf-14
  for (std::size_t i = 0; i < from.size(); ++i) skel19.col(static_cast<Eigen::Index>(i)) = p.joints[from[i]].pos;
  for (HeadRule rule : {HeadRule::kFourDA, HeadRule::kVoxelPose}) {
    const ShelfPose ours = to_shelf14(p, rule), theirs = skel19_to_shelf14(skel19, {}, rule);
    EXPECT_EQ(theirs.num_valid(), 14) << head_rule_name(rule);
    EXPECT_TRUE(theirs.joints.isApprox(ours.joints)) << head_rule_name(rule);
  }
  EXPECT_FALSE(skel19_to_shelf14(skel19, {}, HeadRule::kVoxelPose)
                   .joints.col(kShelfTopHead)
                   .isApprox(skel19_to_shelf14(skel19).joints.col(kShelfTopHead)));  // the default is 4DA's
}

}  // namespace
}  // namespace edgescene::eval
