#include <gtest/gtest.h>

#include "backend/pose3d/triangulation.hpp"
#include "fixtures.hpp"

namespace edgescene::pose3d {
namespace {

// A 1.2 m child (the fixture's person scaled about its feet), joints with a 1 cm triangulation σ.
Person3D child() {
  Person3D p = test::standing_person(0, 0);
  for (auto& j : p.joints) {
    j.pos *= 1.2 / 1.74;
    j.cov = Eigen::Matrix3d::Identity() * 1e-4;
  }
  return p;
}

BoneLengths lengths_of(const Person3D& p) {
  BoneLengths L;
  const auto bones = bone_priors();
  for (int b = 0; b < kNumBones; ++b) L[b] = {(p.joints[bones[b].a].pos - p.joints[bones[b].b].pos).norm(), 0.02};
  return L;
}

double inflation(const Person3D& before, const Person3D& after, int joint) {
  return after.joints[joint].cov(0, 0) - before.joints[joint].cov(0, 0);
}

TEST(LimbCheck, AChildAgainstItsOwnLengthsIsNotAViolation) {
  const Person3D p = child();
  const BoneLengths own = lengths_of(p);
  Person3D absolute = p, against_own = p;
  TriangulationOptions o;
  inflate_limb_violations(absolute, o);  // the adult priors: the child's shins are 15 cm short
  inflate_limb_violations(against_own, o, &own);
  EXPECT_GT(inflation(p, absolute, kLAnkle), 1e-3);  // σ grows by more than 3 cm
  // Every bone's child joint uninflated (the shoulders also carry the shoulder-width check, which
  // has no dead zone).
  for (int j = 0; j < kNumJoints; ++j) {
    if (j == kLShoulder || j == kRShoulder) continue;
    EXPECT_NEAR(inflation(p, against_own, j), 0, 1e-12) << joint_name(j);
  }
  EXPECT_LT(inflation(p, against_own, kLShoulder), inflation(p, absolute, kLShoulder) + 1e-12);
}

TEST(LimbCheck, OwnLengthsIgnoreJitterWithinTheDeadZoneButCatchAWrongJoint) {
  const Person3D p = child();
  const BoneLengths own = lengths_of(p);
  TriangulationOptions o;
  // 3 cm along the forearm: within 3 σ of the scaled prior (σ ≈ 4.3 cm for a child's forearm).
  Person3D jitter = p;
  const Eigen::Vector3d forearm = (p.joints[kLWrist].pos - p.joints[kLElbow].pos).normalized();
  jitter.joints[kLWrist].pos += 0.03 * forearm;
  Person3D checked = jitter;
  inflate_limb_violations(checked, o, &own);
  EXPECT_NEAR(inflation(jitter, checked, kLWrist), 0, 1e-12);
  // The wrist on another person, 40 cm away: inflated as with the priors.
  Person3D wrong = p;
  wrong.joints[kLWrist].pos += 0.4 * forearm;
  checked = wrong;
  inflate_limb_violations(checked, o, &own);
  EXPECT_GT(inflation(wrong, checked, kLWrist), 1e-3);
  // Without the dead zone even the jitter counts.
  o.limb_dead_zone = 0;
  checked = jitter;
  inflate_limb_violations(checked, o, &own);
  EXPECT_GT(inflation(jitter, checked, kLWrist), 1e-6);
}

}  // namespace
}  // namespace edgescene::pose3d
