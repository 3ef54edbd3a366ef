#include "sensor/keypoint_depth.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace edgescene::sensor {
namespace {

DepthImage flat(int w, int h, float z) { return DepthImage(w, h, 1, z); }

Person2D person_at(double u0, double v0, double conf = 0.9) {
  Person2D p;
  for (int k = 0; k < kNumCocoJoints; ++k) {
    p.keypoints[k].px = Eigen::Vector2d(u0 + 3 * (k % 4), v0 + 6 * k);
    p.keypoints[k].conf = conf;
  }
  p.update_score_and_box();
  return p;
}

TEST(KeypointDepth, QuantileOfWindowSkipsInvalid) {
  DepthImage d = flat(20, 20, 0);
  // 5×5 window at (10,10): values 1.0 … 2.4 in steps of 0.1, three invalid (NaN, 0, 20 m).
  int i = 0;
  for (int y = 8; y <= 12; ++y)
    for (int x = 8; x <= 12; ++x) d.at(x, y) = 1.0f + 0.1f * (i++ % 15);
  d.at(8, 8) = std::numeric_limits<float>::quiet_NaN();
  d.at(9, 8) = 0;
  d.at(10, 8) = 20;
  KeypointDepthOptions o;
  const double z33 = window_depth(d, 10, 10, 0.33, o);
  const double z80 = window_depth(d, 10, 10, 0.80, o);
  EXPECT_GT(z33, 1.0);
  EXPECT_LT(z33, z80);
  // 22 valid values; the 33 % quantile is index int(0.33·22) = 7 of the sorted list.
  EXPECT_NEAR(z33, 1.5, 1e-5);
  EXPECT_EQ(window_depth(flat(20, 20, std::numeric_limits<float>::quiet_NaN()), 10, 10, 0.33, o), 0.0);
}

TEST(KeypointDepth, SigmaFollowsLogistic) {
  EXPECT_NEAR(keypoint_depth_sigma(0.65, 1.0), 0.15 + 0.30, 1e-9);
  EXPECT_LT(keypoint_depth_sigma(0.95, 0.95), 0.16);
  EXPECT_GT(keypoint_depth_sigma(0.3, 0.9), 0.74);
}

TEST(KeypointDepth, FlatDepthGivesEveryJointThatDepth) {
  Person2D p = person_at(50, 10);
  const DepthImage d = flat(200, 200, 2.5f);
  EXPECT_EQ(estimate_keypoint_depth(p, d), kNumCocoJoints);
  for (int k = 0; k < kNumCocoJoints; ++k) {
    EXPECT_NEAR(p.keypoints[k].depth, 2.5, 1e-6);
    EXPECT_GT(p.keypoints[k].depth_sigma, 0.14);
  }
}

TEST(KeypointDepth, AllNanDepthLeavesJointsWithoutDepth) {
  Person2D p = person_at(50, 10);
  EXPECT_EQ(estimate_keypoint_depth(p, flat(200, 200, std::numeric_limits<float>::quiet_NaN())), 0);
  for (int k = 0; k < kNumCocoJoints; ++k) EXPECT_EQ(p.keypoints[k].depth, 0.0);
}

TEST(KeypointDepth, JointOnOccluderTakesTorsoDepth) {
  Person2D p = person_at(50, 10);
  DepthImage d = flat(200, 200, 3.0f);
  // A table in front of the left wrist (joint 9): 1.2 m.
  const Eigen::Vector2d w = p.keypoints[kLWrist].px;
  for (int y = -3; y <= 3; ++y)
    for (int x = -3; x <= 3; ++x) d.at(int(w.x()) + x, int(w.y()) + y) = 1.2f;
  estimate_keypoint_depth(p, d);
  EXPECT_NEAR(p.keypoints[kLWrist].depth, 3.0, 1e-6);
  EXPECT_NEAR(p.keypoints[kLWrist].depth_sigma, 0.75, 1e-9);
  EXPECT_LT(p.keypoints[kRWrist].depth_sigma, 0.2);
}

TEST(KeypointDepth, TorsoSidesThatDisagreeTakeTheFartherSide) {
  Person2D p = person_at(50, 10);
  DepthImage d = flat(200, 200, 3.0f);
  // Something at 1.5 m covers the left shoulder and hip: the reference is the right side (3 m).
  for (int k : {kLShoulder, kLHip}) {
    const Eigen::Vector2d q = p.keypoints[k].px;
    for (int y = -2; y <= 2; ++y)
      for (int x = -2; x <= 2; ++x) d.at(int(std::lround(q.x())) + x, int(std::lround(q.y())) + y) = 1.5f;
  }
  estimate_keypoint_depth(p, d);
  EXPECT_NEAR(p.keypoints[kLShoulder].depth, 3.0, 1e-6);
  EXPECT_NEAR(p.keypoints[kLShoulder].depth_sigma, 0.75, 1e-9);
}

TEST(KeypointDepth, AnklesUseTheUpperQuantile) {
  Person2D p = person_at(50, 10);
  DepthImage d = flat(200, 200, 3.0f);
  // The ankle window straddles the person (3.0 m) and the nearer floor below (2.6 m).
  const Eigen::Vector2d a = p.keypoints[kLAnkle].px;
  for (int y = 0; y <= 2; ++y)
    for (int x = -2; x <= 2; ++x) d.at(int(a.x()) + x, int(a.y()) + y) = 2.6f;
  estimate_keypoint_depth(p, d);
  EXPECT_NEAR(p.keypoints[kLAnkle].depth, 3.0, 1e-6);
}

TEST(KeypointDepth, SmallerOfTwoOverlappingPersonsGetsNoDepth) {
  std::vector<Person2D> ps{person_at(50, 10), person_at(58, 20)};
  ps[1].keypoints[0].px.x() -= 2;  // slightly different extents
  for (auto& p : ps) p.update_score_and_box();
  ps[0].box = Eigen::Vector4d(0, 0, 100, 100);
  ps[1].box = Eigen::Vector4d(70, 0, 120, 60);  // IoU ≈ 0.13
  const auto ok = depth_eligible(ps);
  EXPECT_TRUE(ok[0]);
  EXPECT_FALSE(ok[1]);
}

}  // namespace
}  // namespace edgescene::sensor
