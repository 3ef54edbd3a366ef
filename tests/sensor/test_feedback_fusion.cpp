#include "sensor/feedback_fusion.hpp"

#include <gtest/gtest.h>

#include "heatmap_fixture.hpp"
#include "sensor/heatmap_decoder.hpp"
#include "sensor/sensor_node.hpp"
#include "sensor/sensor_node_options.hpp"

namespace edgescene::sensor {
namespace {

FeedbackPerson feedback_for(const Person2D& p, int track) {
  FeedbackPerson f;
  f.track_id = track;
  for (int k = 0; k < kCocoJoints; ++k) {
    f.joints[k].px = p.keypoints[k].px;
    f.joints[k].cov = Eigen::Matrix2d::Identity() * 16;
    f.joints[k].score = 0.8;
  }
  f.box = p.box;
  return f;
}

TEST(FeedbackFusion, WeightsAreTheOriginals) {
  FeedbackFusionOptions o;
  EXPECT_NEAR(o.a(), 0.8334, 1e-3);
  EXPECT_NEAR(o.b(), 12.98, 1e-2);
}

TEST(FeedbackFusion, AssociationRejectsLowIou) {
  Feedback fb;
  FeedbackPerson a, b;
  a.box = Eigen::Vector4d(0, 0, 100, 200);
  b.box = Eigen::Vector4d(300, 0, 400, 200);
  fb.persons = {a, b};
  const auto as = associate_feedback({Eigen::Vector4d(310, 10, 410, 210), Eigen::Vector4d(150, 0, 250, 200)}, fb);
  EXPECT_EQ(as[0], 1);
  EXPECT_EQ(as[1], -1);
}

TEST(FeedbackFusion, RenderedPeakSitsAtTheFeedbackPixel) {
  JointHeatmaps g = test::empty_heatmaps(Eigen::Vector4d(0, 0, 192, 192));  // 4 px per cell
  FeedbackPerson f;
  f.joints[kNose].px = Eigen::Vector2d(82, 50);
  f.joints[kNose].cov = Eigen::Matrix2d::Identity() * 4;  // 2 px σ = 0.5 cells
  f.joints[kNose].score = 1;
  const std::vector<float> F = render_feedback_heatmaps(f, g);
  const float* p = F.data();
  const int best = int(std::max_element(p, p + 48 * 48) - p);
  const Eigen::Vector2d px = g.grid_to_image * Eigen::Vector3d(best % 48, best / 48, 1);
  EXPECT_LT((px - f.joints[kNose].px).norm(), 2.9);
  // Peak = σ0 / √λmax with λmax = 0.25 + 2.25 cells².
  EXPECT_NEAR(*std::max_element(p, p + 48 * 48), 1.5 / std::sqrt(2.5), 0.1);
  // Joints without feedback stay zero.
  EXPECT_EQ(*std::max_element(F.begin() + 48 * 48, F.begin() + 2 * 48 * 48), 0.f);
}

// A person whose left wrist the network puts on a distractor (0.6) and only weakly at the true place (0.35).
const Eigen::Vector2d kWristTruth(245, 250), kWristDistractor(285, 180);
JointHeatmaps wrist_on_a_distractor() {
  JointHeatmaps h = test::person_heatmaps(Eigen::Vector4d(200, 100, 300, 400));
  std::fill(h.joint(kLWrist), h.joint(kLWrist) + 48 * 48, 0.f);
  test::add_blob(h, kLWrist, kWristDistractor, 0.6);
  test::add_blob(h, kLWrist, kWristTruth, 0.35);
  return h;
}

TEST(FeedbackFusion, FeedbackJointMovesAWrongDetection) {
  JointHeatmaps h = wrist_on_a_distractor();
  const Eigen::Vector2d truth = kWristTruth, wrong = kWristDistractor;
  const Person2D before = decode_heatmaps(h);
  ASSERT_LT((before.keypoints[kLWrist].px - wrong).norm(), 4.0);
  Person2D ref = before;
  ref.keypoints[kLWrist].px = truth;
  fuse_feedback(h, feedback_for(ref, 7));
  const Person2D after = decode_heatmaps(h);
  EXPECT_LT((after.keypoints[kLWrist].px - truth).norm(), 4.0);
  EXPECT_EQ(h.track_id, 7);
  // Joints that agreed with the feedback stay where they were.
  EXPECT_LT((after.keypoints[kNose].px - before.keypoints[kNose].px).norm(), 1.0);
}

TEST(FeedbackFusion, OwnHeatmapLocalisesWhileTheFeedbackPicksTheMode) {
  JointHeatmaps h = wrist_on_a_distractor();
  const Eigen::Vector2d truth = kWristTruth;
  // The network put the right ankle only onto the left one's place (collapsed), not where it is.
  std::fill(h.joint(kRAnkle), h.joint(kRAnkle) + 48 * 48, 0.f);
  test::add_blob(h, kRAnkle, Eigen::Vector2d(220, 390), 0.5);
  const JointHeatmaps own = h;
  const Person2D mine = decode_heatmaps(own);
  Person2D ref = mine;
  ref.keypoints[kLWrist].px = truth;
  FeedbackPerson f = feedback_for(ref, 7);
  f.joints[kNose].px += Eigen::Vector2d(12, 0);  // the prediction is 1.5 cells off
  f.joints[kNose].cov = Eigen::Matrix2d::Identity() * 400;
  f.joints[kRAnkle].px = Eigen::Vector2d(260, 390);
  fuse_feedback(h, f);
  Person2D p = decode_heatmaps(h);
  const double pulled = (p.keypoints[kNose].px - mine.keypoints[kNose].px).norm();
  ASSERT_GT(pulled, 0.5) << "the fused peak leans towards the prediction";
  ASSERT_LT((p.keypoints[kLWrist].px - truth).norm(), 4.0) << "the feedback picked the true mode";
  const Eigen::Vector2d ankle = p.keypoints[kRAnkle].px;
  ASSERT_GT(p.keypoints[kRAnkle].conf, 0.3) << "the feedback alone makes a peak";
  const double nose_conf = p.keypoints[kNose].conf;
  const int moved = localise_on_own_heatmaps(p, own);
  EXPECT_GE(moved, 15);
  EXPECT_LT((p.keypoints[kNose].px - mine.keypoints[kNose].px).norm(), 0.05) << "was " << pulled << " px off";
  EXPECT_LT((p.keypoints[kNose].cov - mine.keypoints[kNose].cov).norm(), 1e-6 * mine.keypoints[kNose].cov.norm());
  EXPECT_EQ(p.keypoints[kNose].conf, nose_conf) << "the fused confidence stays";
  // The wrist stays on the true mode, now at the own blob's peak there, not on the distractor.
  EXPECT_LT((p.keypoints[kLWrist].px - truth).norm(), 1.0);
  // No own blob under the ankle's fused peak: it keeps what the fusion gave, not the collapsed blob.
  EXPECT_EQ(p.keypoints[kRAnkle].px, ankle);
  EXPECT_GT((ankle - Eigen::Vector2d(220, 390)).norm(), 30.0);
}

TEST(FeedbackFusion, InPlaceFusionEqualsFusingTheRenderedPlanesBitForBit) {
  // fuse_feedback touches only the joints' 3σ windows; the paper's H + a·F + b·H⊙F over the whole
  // rendered F (zero elsewhere) must give the same floats everywhere, with joints near the crop edge
  // (clipped windows), a wide one and one without feedback.
  const Eigen::Vector4d box(200, 100, 300, 400);
  JointHeatmaps h = test::person_heatmaps(box);
  Person2D ref = decode_heatmaps(h);
  FeedbackPerson f = feedback_for(ref, 3);
  f.joints[kNose].px = Eigen::Vector2d(box[0] - 20, box[1]);  // partly outside the crop
  f.joints[kLWrist].cov = Eigen::Matrix2d::Identity() * 900;  // 30 px σ
  f.joints[kRAnkle].score = 0;                                // no feedback for this joint
  const std::vector<float> F = render_feedback_heatmaps(f, h);
  ASSERT_EQ(F.size(), h.heat.size());
  const FeedbackFusionOptions o;
  const float a = static_cast<float>(o.a()), b = static_cast<float>(o.b());
  std::vector<float> expected = h.heat;
  for (std::size_t i = 0; i < expected.size(); ++i) expected[i] += a * F[i] + b * expected[i] * F[i];
  fuse_feedback(h, f, o);
  std::size_t touched = 0;
  for (float v : F) touched += v != 0;
  EXPECT_GT(touched, 1000u);
  EXPECT_TRUE(h.heat == expected);
}

Camera cam() {
  Eigen::Matrix3d K;
  K << 400, 0, 319.5, 0, 400, 239.5, 0, 0, 1;
  return Camera("cam", CameraKind::kRgbd, {640, 480}, K, {}, Eigen::Isometry3d::Identity());
}

TEST(FeedbackFusion, OccludedJointIsReplacedAndFlagged) {
  SensorNode node(cam(), SensorNodeOptions{});
  HeatmapFrame f;
  f.stamp = from_seconds(10.0);
  f.image_width = 640;
  f.image_height = 480;
  f.persons.push_back(test::person_heatmaps(Eigen::Vector4d(200, 100, 300, 400)));
  f.depth = DepthImage(640, 480, 1, 3.f);
  const Person2D seen = node.process(f).poses.persons.at(0);
  Feedback fb;
  fb.camera_id = "cam";
  fb.sensor_stamp = f.stamp;
  FeedbackPerson fp = feedback_for(seen, 3);
  fp.joints[kRKnee].occluded = true;
  fp.joints[kRKnee].px += Eigen::Vector2d(6, 3);  // the backend's estimate differs a little
  fb.persons = {fp};
  node.apply(fb, f.stamp + from_seconds(0.08));
  EXPECT_NEAR(node.feedback_delay(), 0.08, 1e-9);
  f.stamp += from_seconds(1.0 / 30);
  const SensorOutput out = node.process(f);
  ASSERT_EQ(out.poses.persons.size(), 1u);
  const Person2D& p = out.poses.persons[0];
  EXPECT_TRUE(p.keypoints[kRKnee].occluded);
  EXPECT_EQ(p.keypoints[kRKnee].px, fp.joints[kRKnee].px);
  EXPECT_EQ(p.keypoints[kRKnee].cov, fp.joints[kRKnee].cov);
  EXPECT_EQ(p.keypoints[kRKnee].depth, 0.0);  // occluded joints get no depth
  EXPECT_FALSE(p.keypoints[kLKnee].occluded);
  EXPECT_EQ(p.track_id, 3);
  EXPECT_NEAR(out.poses.feedback_delay, 0.08, 1e-9);
  // Stale feedback (≥ 1 s old) is not used.
  f.stamp += from_seconds(1.0);
  const SensorOutput late = node.process(f);
  EXPECT_EQ(late.poses.feedback_delay, -1);
  EXPECT_FALSE(late.poses.persons.at(0).keypoints[kRKnee].occluded);
}

TEST(FeedbackFusion, FullyOccludedPersonIsReAdded) {
  SensorNode node(cam(), SensorNodeOptions{});
  HeatmapFrame f;
  f.stamp = from_seconds(3.0);
  f.image_width = 640;
  f.image_height = 480;
  f.persons.push_back(test::person_heatmaps(Eigen::Vector4d(200, 100, 300, 400)));
  const Person2D seen = node.process(f).poses.persons.at(0);
  // The backend also tracks a person behind a cabinet at x ≈ 450: 14 of 17 joints occluded.
  Person2D hidden = seen;
  for (auto& k : hidden.keypoints) k.px.x() += 250;
  hidden.update_score_and_box();
  FeedbackPerson fp = feedback_for(hidden, 9);
  for (int k = 3; k < kCocoJoints; ++k) fp.joints[k].occluded = true;
  Feedback fb;
  fb.sensor_stamp = f.stamp;
  fb.persons = {feedback_for(seen, 4), fp};
  node.apply(fb, f.stamp + from_seconds(0.1));
  f.stamp += from_seconds(0.05);
  const SensorOutput out = node.process(f);
  ASSERT_EQ(out.poses.persons.size(), 2u);
  const Person2D& re = out.poses.persons[1];
  EXPECT_EQ(re.track_id, 9);
  EXPECT_EQ(re.score, 0.0);
  for (int k = 0; k < kCocoJoints; ++k) EXPECT_TRUE(re.keypoints[k].occluded) << k;
  EXPECT_EQ(node.counters().readded, 1);
  // A feedback person that is mostly visible but has no detection is not re-added.
  for (int k = 3; k < kCocoJoints; ++k) fb.persons[1].joints[k].occluded = k > 12;
  node.apply(fb, f.stamp);
  fb.sensor_stamp = f.stamp;
  node.apply(fb, f.stamp);
  EXPECT_EQ(node.process(f).poses.persons.size(), 1u);
}

}  // namespace
}  // namespace edgescene::sensor
