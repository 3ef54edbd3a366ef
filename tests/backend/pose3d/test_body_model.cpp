#include "backend/pose3d/body_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "backend/pose3d/pose_pipeline.hpp"
#include "backend/pose3d/pose_pipeline_options.hpp"
#include "fixtures.hpp"

namespace edgescene::pose3d {
namespace {

// The fixture's person scaled about its feet to a stature (its head top is ≈ 1.74 m).
Person3D scaled_person(double stature, double yaw = 0) {
  Person3D p = test::standing_person(0, 0, yaw);
  for (auto& j : p.joints) j.pos *= stature / 1.74;
  return p;
}

std::array<double, kNumBones> true_lengths(const Person3D& p) {
  std::array<double, kNumBones> L{};
  const auto bones = bone_priors();
  for (int b = 0; b < kNumBones; ++b) L[b] = (p.joints[bones[b].a].pos - p.joints[bones[b].b].pos).norm();
  return L;
}

// A triangulated person: joint noise σ (m), every joint from 4 views with a small reprojection error.
Person3D measured(const Person3D& truth, double sigma, std::mt19937& rng) {
  std::normal_distribution<double> n(0, sigma);
  Person3D p = truth;
  for (auto& j : p.joints) {
    j.pos += Eigen::Vector3d(n(rng), n(rng), n(rng));
    j.views = 4;
    j.reprojection = 0.002;
  }
  return p;
}

TEST(BodyModel, StartsFromThePriorsScaledToThePersonsSize) {
  std::mt19937 rng(1);
  const BodyModelOptions o;
  EXPECT_NEAR(body_scale(measured(scaled_person(1.2), 0.01, rng), o), 1.2 / 1.8, 0.08);
  EXPECT_NEAR(body_scale(measured(scaled_person(1.95), 0.01, rng), o), 1.95 / 1.8, 0.1);
  Person3D unusable = scaled_person(1.2);  // two-view joints only: no size evidence, the priors as they are
  for (auto& j : unusable.joints) j.views = 2;
  EXPECT_DOUBLE_EQ(body_scale(unusable, o), 1.0);
}

TEST(BodyModel, ConvergesWithinASecondOfGoodFrames) {
  for (double stature : {1.2, 1.95}) {
    SCOPED_TRACE(stature);
    std::mt19937 rng(2);
    const Person3D truth = scaled_person(stature);
    const auto L = true_lengths(truth);
    BodyModel body;
    body.initialise(measured(truth, 0.01, rng));
    for (int k = 0; k < 30; ++k) body.update(measured(truth, 0.01, rng));
    const BoneLengths est = body.lengths();
    for (int b = 0; b < kNumBones; ++b) EXPECT_NEAR(est[b].length, L[b], 0.01) << joint_name(bone_priors()[b].b);
    EXPECT_NEAR(body.stature(), stature, 0.12);
  }
}

TEST(BodyModel, OneOutlierViewDoesNotMakeTheLengthsJump) {
  std::mt19937 rng(3);
  const Person3D truth = scaled_person(1.72);
  BodyModel body;
  body.initialise(measured(truth, 0.01, rng));
  for (int k = 0; k < 60; ++k) body.update(measured(truth, 0.01, rng));
  const BoneLengths before = body.lengths();
  // One frame in which a view put the left wrist on another person: 30 cm off, yet within the gates.
  Person3D bad = measured(truth, 0.01, rng);
  bad.joints[kLWrist].pos += Eigen::Vector3d(0.3, 0, 0);
  body.update(bad);
  const BoneLengths after = body.lengths();
  for (int b = 0; b < kNumBones; ++b) EXPECT_NEAR(after[b].length, before[b].length, 0.002) << b;
  // The same wrong wrist with joints that look 10× more precise than the others: weighted, yet bounded.
  BodyModel weighted = body;
  Person3D sharp = bad;
  for (auto& j : sharp.joints) j.cov *= 0.01;
  weighted.update(sharp);
  for (int b = 0; b < kNumBones; ++b) EXPECT_NEAR(weighted.lengths()[b].length, after[b].length, 0.006) << b;
  // A joint with a broken (NaN) covariance gives its bones no sample: the lengths stay finite and put.
  BodyModel broken = body;
  Person3D nan_cov = measured(truth, 0.01, rng);
  nan_cov.joints[kLWrist].cov(0, 0) = std::numeric_limits<double>::quiet_NaN();
  broken.update(nan_cov);
  EXPECT_EQ(broken.samples(12), body.samples(12));  // the left forearm
  for (int b = 0; b < kNumBones; ++b) EXPECT_TRUE(std::isfinite(broken.lengths()[b].length)) << b;
  // A joint whose triangulation left a large reprojection error is no sample at all.
  Person3D gated = bad;
  gated.joints[kLWrist].reprojection = 0.05;
  const int forearm = 12;  // kLElbow → kLWrist in bone_priors()
  ASSERT_EQ(bone_priors()[forearm].b, kLWrist);
  const int samples = body.samples(forearm);
  const BodyModelOptions own{.symmetry_sigma = 0};  // without the pull of the (sampled) right forearm
  const double ref = body.lengths(own)[forearm].length;
  body.update(gated);
  EXPECT_EQ(body.samples(forearm), samples);
  EXPECT_DOUBLE_EQ(body.lengths(own)[forearm].length, ref);
}

// Half the frames fix the joints to 1 cm, half only to 6 cm, each with its covariance. Noise across a
// bone only adds length, so the plain mean of the samples comes out long; weighted by each sample's
// precision the estimate stays on the true length.
double mean_limb_bias(bool precision_weighted) {
  std::mt19937 rng(6);
  const Person3D truth = scaled_person(1.75);
  const auto L = true_lengths(truth);
  const BodyModelOptions o{.precision_weighted = precision_weighted};
  const auto frame = [&](int k) {
    const double sigma = k % 2 ? 0.06 : 0.01;
    Person3D p = measured(truth, sigma, rng);
    for (auto& j : p.joints) j.cov = Eigen::Matrix3d::Identity() * sigma * sigma;
    return p;
  };
  BodyModel body;
  body.initialise(frame(0), o);
  for (int k = 0; k < 300; ++k) body.update(frame(k), o);
  const BoneLengths est = body.lengths(o);
  double bias = 0;
  int n = 0;
  for (int b = 0; b < kNumBones; ++b) {
    if (bone_priors()[b].length < 0.25) continue;  // thighs, shanks, upper arms, forearms, trunk
    bias += est[b].length - L[b];
    ++n;
  }
  return bias / n;
}

TEST(BodyModel, ImpreciseFramesDoNotMakeTheBonesLong) {
  const double weighted = mean_limb_bias(true), plain = mean_limb_bias(false);
  EXPECT_LT(std::abs(weighted), 0.002);
  EXPECT_GT(plain, 0.004);  // the bias the weighting removes
}

TEST(BodyModel, AbsolutePriorsOptionReturnsTheOriginalsTable) {
  BodyModel body;
  body.initialise(scaled_person(1.2));
  const BoneLengths L = body.lengths(BodyModelOptions{.absolute_bone_priors = true});
  for (int b = 0; b < kNumBones; ++b) EXPECT_DOUBLE_EQ(L[b].length, bone_priors()[b].length);
}

// End to end: a child and a tall adult, projected into a ring of cameras with 2 px noise, get their
// own bone lengths in the fused output; with the absolute priors the child does not.
std::array<double, kNumBones> fused_lengths(double stature, bool absolute) {
  const Rig rig = test::ring_rig(6);
  PosePipelineOptions o;
  o.tracker.body.absolute_bone_priors = absolute;
  PosePipeline pipeline(rig, o);
  std::mt19937 rng(4);
  std::array<double, kNumBones> sum{};
  int n = 0;
  for (int k = 0; k < 45; ++k) {  // 1.5 s at 30 Hz, turning slowly
    const Person3D truth = scaled_person(stature, 0.3 * k / 30.0);
    FrameSet fs;
    fs.stamp = from_seconds(k / 30.0);
    for (const Camera& c : rig.cameras) fs.views.push_back(test::project_view(c, {truth}, fs.stamp, 2.0, &rng));
    const PoseFrameResult r = pipeline.process(fs);
    if (k < 35 || r.fused.persons.size() != 1) continue;
    const Person3D& p = r.fused.persons[0];
    const auto bones = bone_priors();
    for (int b = 0; b < kNumBones; ++b) sum[b] += (p.joints[bones[b].a].pos - p.joints[bones[b].b].pos).norm();
    ++n;
  }
  EXPECT_EQ(n, 10);
  for (double& s : sum) s /= std::max(n, 1);
  return sum;
}

TEST(BodyModel, ChildAndTallAdultConvergeToTheirTrueBoneLengths) {
  for (double stature : {1.2, 1.95}) {
    SCOPED_TRACE(stature);
    const auto L = true_lengths(scaled_person(stature));
    const auto est = fused_lengths(stature, false);
    for (int b = 0; b < kNumBones; ++b) EXPECT_NEAR(est[b], L[b], 0.01) << joint_name(bone_priors()[b].b);
  }
  // The original's absolute priors pull the child's legs towards an adult's by more than 1 cm.
  const auto L = true_lengths(scaled_person(1.2));
  const auto abs = fused_lengths(1.2, true);
  EXPECT_GT(abs[2] - L[2], 0.01);  // right thigh
}

// End to end: in one frame one camera puts the left wrist and knee 60 px off (another person's limb).
// The fused skeleton's lengths then and afterwards stay those of the same run without the outlier.
std::vector<std::array<double, kNumBones>> fused_lengths_per_frame(int outlier_frame) {
  const Rig rig = test::ring_rig(6);
  PosePipeline pipeline(rig, PosePipelineOptions{});
  std::mt19937 rng(5);
  std::vector<std::array<double, kNumBones>> out;
  for (int k = 0; k < 45; ++k) {
    const Person3D truth = scaled_person(1.7, 0.3 * k / 30.0);
    FrameSet fs;
    fs.stamp = from_seconds(k / 30.0);
    for (const Camera& c : rig.cameras) fs.views.push_back(test::project_view(c, {truth}, fs.stamp, 2.0, &rng));
    if (k == outlier_frame)
      for (int j : {kLWrist, kLKnee}) fs.views[0].persons[0].keypoints[j].px += Eigen::Vector2d(60, 0);
    const PoseFrameResult r = pipeline.process(fs);
    std::array<double, kNumBones> L{};
    L.fill(-1);
    if (r.fused.persons.size() == 1) {
      const auto bones = bone_priors();
      const Person3D& p = r.fused.persons[0];
      for (int b = 0; b < kNumBones; ++b) L[b] = (p.joints[bones[b].a].pos - p.joints[bones[b].b].pos).norm();
    }
    out.push_back(L);
  }
  return out;
}

TEST(BodyModel, FusedLengthsDoNotJumpWithOneOutlierView) {
  const int outlier = 35;  // after a second of good frames
  const auto clean = fused_lengths_per_frame(-1);
  const auto bad = fused_lengths_per_frame(outlier);
  for (int k = outlier; k < 45; ++k)
    for (int b = 0; b < kNumBones; ++b) {
      ASSERT_GT(clean[k][b], 0);
      ASSERT_GT(bad[k][b], 0);
      EXPECT_NEAR(bad[k][b], clean[k][b], k == outlier ? 0.01 : 0.003)
          << "frame " << k << " " << joint_name(bone_priors()[b].b);
    }
}

}  // namespace
}  // namespace edgescene::pose3d
