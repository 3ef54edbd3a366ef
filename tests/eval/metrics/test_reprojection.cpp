#include <gtest/gtest.h>

#include <cmath>

#include "eval/metrics/reprojection.hpp"

namespace edgescene::eval {
namespace {

Camera camera(const std::string& id, double x) {
  Eigen::Matrix3d K;
  K << 1000, 0, 640, 0, 1000, 360, 0, 0, 1;
  // Looking along world +y from y = −5 (camera z = world y, camera y = −world z).
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  T.translation() = Eigen::Vector3d(x, -5, 1);
  return Camera(id, CameraKind::kRgb, {1280, 720}, K, Distortion{-0.1, 0.01, 0, 0, 0}, T);
}

Person3D person(double x0, int id) {
  Person3D p;
  p.id = id;
  for (int j = 0; j < kNumJoints; ++j) {
    p.joints[j].pos = Eigen::Vector3d(x0 + 0.03 * (j % 5), 0.02 * j, 0.1 + 0.09 * j);
    p.joints[j].conf = 1;
  }
  return p;
}

// The 2D detection of `p` in `cam`, every joint of class c shifted by offset[c] px along u.
Person2D detection(const Camera& cam, const Person3D& p, const std::array<double, kNumJointClasses>& offset) {
  Person2D d;
  for (int j = 0; j < kNumJoints; ++j) {
    d.keypoints[j].px = *cam.project(p.joints[j].pos) + Eigen::Vector2d(offset[static_cast<int>(joint_class(j))], 0);
    d.keypoints[j].conf = 0.8;
  }
  d.update_score_and_box();
  return d;
}

TEST(Reprojection, RecoversKnownPerClassOffsets) {
  Rig rig;
  rig.cameras = {camera("a", 0), camera("b", 1.5)};
  const std::vector<Person3D> persons = {person(0, 1), person(1.2, 2)};
  const std::array<double, kNumJointClasses> offs = {1, 2, 3, 4, 5, 6, 7, 10};
  std::vector<PoseView> views(2);
  for (int c = 0; c < 2; ++c) {
    views[c].camera_id = rig.cameras[c].id;
    // Listed in the opposite order of the 3D persons: association, not index, must pair them.
    views[c].persons = {detection(rig.cameras[c], persons[1], offs), detection(rig.cameras[c], persons[0], offs)};
    // A false positive far from everybody is not associated.
    Person2D fp = detection(rig.cameras[c], persons[0], offs);
    for (auto& k : fp.keypoints) k.px.x() += 400;
    views[c].persons.push_back(fp);
  }
  const ReprojectionStats s = reprojection_error(rig, views, persons);
  EXPECT_EQ(s.persons_2d, 6);
  EXPECT_EQ(s.associated, 4);
  for (int c = 0; c < kNumJointClasses; ++c) EXPECT_NEAR(s.mean_px(static_cast<JointClass>(c)), offs[c], 1e-6) << c;
  // 17 COCO joints: head 5 × 1, shoulders/elbows/wrists/hips/knees/ankles 2 each.
  EXPECT_EQ(s.count[static_cast<int>(JointClass::kHead)], 4 * 5);
  EXPECT_NEAR(s.avg_px(), (5 * 1 + 2 * (2 + 3 + 4 + 5 + 6 + 7)) / 17.0, 1e-6);
  EXPECT_TRUE(s.samples_px.empty());  // only on request
  // keep_samples: one distance per counted joint, the same values as the sums.
  ReprojectionOptions keep;
  keep.keep_samples = true;
  ReprojectionStats k = reprojection_error(rig, views, persons, keep);
  long n = 0;
  double sum = 0;
  for (int c = 0; c < kNumJointClasses; ++c) n += k.count[c], sum += k.sum_px[c];
  ASSERT_EQ(static_cast<long>(k.samples_px.size()), n);
  double sample_sum = 0;
  for (double e : k.samples_px) sample_sum += e;
  EXPECT_NEAR(sample_sum, sum, 1e-9);
  const ReprojectionStats copy = k;
  k.add(copy);
  EXPECT_EQ(static_cast<long>(k.samples_px.size()), 2 * n);
}

TEST(Reprojection, ConfidenceOcclusionAndGate) {
  Rig rig;
  rig.cameras = {camera("a", 0)};
  const std::vector<Person3D> persons = {person(0, 1)};
  std::array<double, kNumJointClasses> offs{};
  offs.fill(2);
  PoseView v;
  v.camera_id = "a";
  v.persons = {detection(rig.cameras[0], persons[0], offs)};
  v.persons[0].keypoints[kLWrist].px.x() += 100;  // an outlier joint...
  v.persons[0].keypoints[kLWrist].conf = 0.05;    // ...with a low score
  ReprojectionOptions o;
  EXPECT_GT(reprojection_error(rig, {v}, persons, o).mean_px(JointClass::kWrists), 2.5);
  o.min_conf = 0.1;
  EXPECT_NEAR(reprojection_error(rig, {v}, persons, o).mean_px(JointClass::kWrists), 2, 1e-6);
  v.persons[0].keypoints[kLWrist].conf = 0.8;
  v.persons[0].keypoints[kLWrist].occluded = true;
  o.skip_occluded = true;
  EXPECT_NEAR(reprojection_error(rig, {v}, persons, o).mean_px(JointClass::kWrists), 2, 1e-6);
  // A detection 60 px off on every joint is beyond the default 50 px gate.
  offs.fill(60);
  v.persons = {detection(rig.cameras[0], persons[0], offs)};
  const auto far = reprojection_error(rig, {v}, persons);
  EXPECT_EQ(far.associated, 0);
  EXPECT_TRUE(std::isnan(far.avg_px()));
  o = {};
  o.gate_px = 70;
  EXPECT_NEAR(reprojection_error(rig, {v}, persons, o).avg_px(), 60, 1e-6);
}

// Moves a std::string in: assigning a literal trips GCC 12's false -Wrestrict (bug 105329) at -O3.
PoseView view_of(std::string id) {
  PoseView v;
  v.camera_id = std::move(id);
  return v;
}

TEST(Reprojection, UnknownCameraThrowsAndEmptyInputsGiveNoSamples) {
  Rig rig;
  rig.cameras = {camera("a", 0)};
  const PoseView unknown = view_of("zz"), empty = view_of("a");
  EXPECT_THROW(reprojection_error(rig, {unknown}, {}), std::invalid_argument);
  const auto s = reprojection_error(rig, {empty}, {person(0, 1)});
  EXPECT_EQ(s.persons_2d, 0);
  EXPECT_TRUE(std::isnan(s.mean_px(JointClass::kHead)));
}

TEST(Reprojection, StatsAccumulate) {
  ReprojectionStats a, b;
  a.sum_px[0] = 2;
  a.count[0] = 1;
  b.sum_px[0] = 4;
  b.count[0] = 1;
  b.persons_2d = 3;
  a.add(b);
  EXPECT_DOUBLE_EQ(a.mean_px(JointClass::kHead), 3.0);
  EXPECT_EQ(a.persons_2d, 3);
}

}  // namespace
}  // namespace edgescene::eval
