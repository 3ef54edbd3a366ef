#include <gtest/gtest.h>

#include "backend/pose3d/normal_equations.hpp"
#include "backend/pose3d/triangulation.hpp"
#include "fixtures.hpp"

namespace edgescene::pose3d {
namespace {

std::vector<JointObservation> observe(const Rig& rig, const Eigen::Vector3d& X, double noise_norm, std::mt19937& rng) {
  std::normal_distribution<double> n(0, noise_norm);
  std::vector<JointObservation> obs;
  for (const auto& cam : rig.cameras) {
    const Eigen::Vector3d Xc = cam.to_camera(X);
    obs.push_back(make_observation(&cam, Xc.head<2>() / Xc.z() + Eigen::Vector2d(n(rng), n(rng)),
                                   Eigen::Matrix2d::Identity() * std::max(1e-8, noise_norm * noise_norm), 0.9));
  }
  return obs;
}

TEST(Triangulation, ExactWithoutNoise) {
  const Rig rig = test::ring_rig(4);
  std::mt19937 rng(1);
  const Eigen::Vector3d X(0.3, -0.2, 1.1);
  const JointEstimate e = triangulate_joint(observe(rig, X, 0, rng));
  ASSERT_GT(e.conf, 0);
  EXPECT_LT((e.pos - X).norm(), 1e-6);
  EXPECT_EQ(e.views, 4);
}

TEST(Triangulation, OutlierViewIsRemoved) {
  const Rig rig = test::ring_rig(5);
  std::mt19937 rng(2);
  const Eigen::Vector3d X(0.1, 0.4, 1.3);
  auto obs = observe(rig, X, 0.002, rng);
  obs[3].xn += Eigen::Vector2d(0.25, -0.1);  // ~200 px off: a wrong detection
  TriangulationOptions plain;
  plain.max_reprojection = 1e9;  // no pruning
  plain.max_reprojection_px = 0;
  plain.robust_scale = 0;  // and least squares
  const JointEstimate bad = triangulate_joint(obs, plain);
  const JointEstimate good = triangulate_joint(obs);
  EXPECT_EQ(good.views, 4);
  EXPECT_LT((good.pos - X).norm(), 0.02);
  EXPECT_GT((bad.pos - X).norm(), 3 * (good.pos - X).norm());
}

TEST(Triangulation, CollapsedViewsBelowThePruningThresholdPullTheRobustPointLess) {
  // 12 views with 1.5 mm-equivalent noise; 3 of them see the joint "collapsed" 6 cm to one side (an
  // occluder's edge): about 10 px, below the leave-one-out threshold (0.05 ≈ 21 px), so only the
  // robust refinement can discount them. Over 200 draws the Cauchy-weighted point is ≥ 3× closer to the
  // truth than least squares, and on clean data it stays within 10 % of least squares' error.
  const Rig rig = test::ring_rig(12);
  std::mt19937 rng(5);
  const Eigen::Vector3d X(0.2, -0.1, 1.2);
  TriangulationOptions ls;
  ls.robust_scale = 0;
  double robust_err = 0, ls_err = 0, robust_clean = 0, ls_clean = 0;
  for (int k = 0; k < 200; ++k) {
    auto obs = observe(rig, X, 0.001, rng);
    robust_clean += (triangulate_joint(obs).pos - X).norm();
    ls_clean += (triangulate_joint(obs, ls).pos - X).norm();
    for (int v : {1, 2, 3}) {
      const Eigen::Vector3d Xc = rig.cameras[v].to_camera(X + Eigen::Vector3d(0.06, 0, 0));
      obs[v].xn = Xc.head<2>() / Xc.z();
    }
    const JointEstimate r = triangulate_joint(obs), l = triangulate_joint(obs, ls);
    ASSERT_EQ(r.views, 12);  // nothing pruned: the bias is below the threshold
    ASSERT_EQ(l.views, 12);
    robust_err += (r.pos - X).norm();
    ls_err += (l.pos - X).norm();
  }
  EXPECT_LT(robust_err * 3, ls_err) << robust_err / 200 << " vs " << ls_err / 200 << " m";
  EXPECT_LT(robust_clean, 1.1 * ls_clean) << robust_clean / 200 << " vs " << ls_clean / 200 << " m";
}

TEST(Triangulation, PixelGatePrunesAViewTheNormalisedThresholdKeeps) {
  // One of 5 views 0.1 normalised (80 px at f = 800) off: the mean reprojection error lies between the
  // 20 px gate (0.025) and the normalised threshold (0.05, 40 px), so only the pixel gate prunes it.
  const Rig rig = test::ring_rig(5);
  std::mt19937 rng(7);
  const Eigen::Vector3d X(0.1, 0.4, 1.3);
  auto obs = observe(rig, X, 0.001, rng);
  obs[2].xn += Eigen::Vector2d(0.1, 0);
  TriangulationOptions normalised_only;
  normalised_only.max_reprojection_px = 0;
  const JointEstimate kept = triangulate_joint(obs, normalised_only);
  ASSERT_EQ(kept.views, 5);
  ASSERT_GT(kept.reprojection, 20.0 / 800);
  ASSERT_LT(kept.reprojection, 0.05);
  const JointEstimate pruned = triangulate_joint(obs);  // max_reprojection_px = 20 by default
  EXPECT_EQ(pruned.views, 4);
  EXPECT_LT(pruned.reprojection, 20.0 / 800);
  EXPECT_LT((pruned.pos - X).norm(), (kept.pos - X).norm());
}

TEST(Triangulation, CovarianceMatchesEmpiricalScatter) {
  const Rig rig = test::ring_rig(3);
  std::mt19937 rng(3);
  const Eigen::Vector3d X(0, 0, 1.0);
  const double sigma = 0.003;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d predicted = Eigen::Matrix3d::Zero();
  const int N = 400;
  for (int i = 0; i < N; ++i) {
    const JointEstimate e = triangulate_joint(observe(rig, X, sigma, rng));
    scatter += (e.pos - X) * (e.pos - X).transpose();
    predicted += e.cov;
  }
  scatter /= N;
  predicted /= N;
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(std::sqrt(scatter(k, k)), std::sqrt(predicted(k, k)), 0.2 * std::sqrt(predicted(k, k)));
}

TEST(Triangulation, PersonSanityChecksAndMerge) {
  const Rig rig = test::ring_rig(4);
  std::vector<PreparedView> views;
  const Person3D truth = test::standing_person(0.2, 0.1);
  for (int c = 0; c < 4; ++c)
    views.push_back(prepare_view(test::project_view(rig.cameras[c], {truth}, 0), rig.cameras[c], c));
  // Two hypotheses for the same person (split association) merge into one.
  const Hypothesis a{{{0, 0}, {1, 0}}}, b{{{2, 0}, {3, 0}}};
  const auto persons = triangulate_all({a, b}, views, rig);
  ASSERT_EQ(persons.size(), 1u);
  EXPECT_EQ(persons[0].num_valid(), kNumJoints);
  EXPECT_LT(persons[0].mean_distance(truth), 1e-3);
  // A person floating 1.2 m above the floor (ankles at 1.27 m, in view of all cameras) fails the
  // ankle-height check.
  Person3D flying = truth;
  for (auto& j : flying.joints) j.pos.z() += 1.2;
  std::vector<PreparedView> fviews;
  for (int c = 0; c < 4; ++c)
    fviews.push_back(prepare_view(test::project_view(rig.cameras[c], {flying}, 0), rig.cameras[c], c));
  EXPECT_TRUE(triangulate_all({Hypothesis{{{0, 0}, {1, 0}, {2, 0}}}}, fviews, rig).empty());
}

// triangulate_person fills each joint's view arrays straight from the prepared detections (and a
// JointObservation vector past ViewArrays::kMaxViews): the same bits as triangulate_joint on the
// observations, with joints missing in some views and an outlier view.
TEST(Triangulation, PersonJointsMatchTriangulateJointBitForBit) {
  for (const int cameras : {8, ViewArrays::kMaxViews + 6}) {
    const Rig rig = test::ring_rig(cameras);
    std::mt19937 rng(5);
    const Person3D truth = test::standing_person(0.2, 0.1, 0.4);
    std::vector<PreparedView> views;
    Hypothesis hyp;
    // One view's joints shifted: an outlier the mean error over all views still shows (pruned).
    const Eigen::Vector2d outlier_shift = Eigen::Vector2d(60, -40) * (cameras > 8 ? 50 : 1);
    for (int c = 0; c < cameras; ++c) {
      PoseView v = test::project_view(rig.cameras[c], {truth}, 0, 2.0, &rng);
      ASSERT_EQ(v.persons.size(), 1u);
      for (int j = 0; j < kNumJoints; ++j) {
        if ((j + c) % 7 == 0) v.persons[0].keypoints[j].conf = 0;  // missing here
        if (c == 3) v.persons[0].keypoints[j].px += outlier_shift;
      }
      views.push_back(prepare_view(v, rig.cameras[c], c));
      hyp.observations.emplace_back(c, 0);
    }
    TriangulationOptions o;
    o.limb_check = false;  // its covariance inflation is not triangulate_joint's
    const Person3D p = triangulate_person(hyp, views, rig, o);
    int compared = 0;
    for (int j = 0; j < kNumJoints; ++j) {
      std::vector<JointObservation> obs;
      for (const auto& [v, d] : hyp.observations) {
        const PreparedJoint& pj = views[v].persons[d].joints[j];
        if (pj.conf > 0) obs.push_back(make_observation(&rig.cameras[views[v].camera], pj.xn, pj.cov, pj.conf));
      }
      const JointEstimate e = triangulate_joint(obs, o);
      ASSERT_GT(e.conf, 0) << j;
      EXPECT_EQ(p.joints[j].conf, e.conf) << j;
      for (int k = 0; k < 3; ++k) EXPECT_EQ(p.joints[j].pos[k], e.pos[k]) << j;
      for (int k = 0; k < 9; ++k) EXPECT_EQ(p.joints[j].cov(k), e.cov(k)) << j;
      EXPECT_EQ(p.joints[j].views, e.views) << j;
      EXPECT_EQ(p.joints[j].reprojection, e.reprojection) << j;
      compared += e.views < static_cast<int>(obs.size());  // the outlier view pruned
    }
    EXPECT_GT(compared, 0) << cameras;
  }
}

}  // namespace
}  // namespace edgescene::pose3d
