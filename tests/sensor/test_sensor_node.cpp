#include "sensor/sensor_node.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <limits>

#include "core/log_prob.hpp"
#include "core/semantic_classes.hpp"
#include "heatmap_fixture.hpp"
#include "sim/room_depth.hpp"
#include "sensor/pose_estimator.hpp"
#include "sensor/person_detector.hpp"
#include "sensor/sensor_node_options.hpp"

namespace edgescene::sensor {
namespace {

Camera test_camera() {
  Eigen::Matrix3d K;
  K << 400, 0, 319.5, 0, 400, 239.5, 0, 0, 1;
  return Camera("cam", CameraKind::kRgbd, {640, 480}, K, {}, Eigen::Isometry3d::Identity());
}

HeatmapFrame one_person_frame(Stamp stamp) {
  HeatmapFrame f;
  f.camera_id = "cam";
  f.stamp = stamp;
  f.image_width = 640;
  f.image_height = 480;
  f.persons.push_back(test::person_heatmaps(Eigen::Vector4d(200, 100, 300, 400)));
  f.depth = DepthImage(640, 480, 1, 3.0f);
  return f;
}

TEST(SensorNode, HeatmapFrameGivesPersonsWithDepth) {
  SensorNode node(test_camera(), SensorNodeOptions{});
  const SensorOutput out = node.process(one_person_frame(1000));
  ASSERT_EQ(out.poses.persons.size(), 1u);
  const Person2D& p = out.poses.persons[0];
  EXPECT_EQ(p.num_valid(), kCocoJoints);
  EXPECT_GT(p.score, 0.7);
  for (int k = 0; k < kCocoJoints; ++k) EXPECT_NEAR(p.keypoints[k].depth, 3.0, 1e-6);
  EXPECT_EQ(out.poses.feedback_delay, -1);
  EXPECT_FALSE(out.cloud);  // no segmentation in this frame
}

TEST(SensorNode, DeterministicAcrossNodes) {
  SensorNode a(test_camera(), SensorNodeOptions{}), b(test_camera(), SensorNodeOptions{});
  HeatmapFrame f = one_person_frame(5);
  f.persons.push_back(test::person_heatmaps(Eigen::Vector4d(400, 120, 480, 380), 0.7));
  const auto oa = a.process(f), ob = b.process(f);
  ASSERT_EQ(oa.poses.persons.size(), ob.poses.persons.size());
  for (std::size_t i = 0; i < oa.poses.persons.size(); ++i)
    for (int k = 0; k < kCocoJoints; ++k) {
      EXPECT_EQ(oa.poses.persons[i].keypoints[k].px, ob.poses.persons[i].keypoints[k].px);
      EXPECT_EQ(oa.poses.persons[i].keypoints[k].depth, ob.poses.persons[i].keypoints[k].depth);
    }
}

TEST(SensorNode, DuplicateCropsAreSuppressed) {
  SensorNode node(test_camera(), SensorNodeOptions{});
  HeatmapFrame f = one_person_frame(5);
  f.persons.push_back(test::person_heatmaps(Eigen::Vector4d(205, 105, 305, 405), 0.6));
  EXPECT_EQ(node.process(f).poses.persons.size(), 1u);
}

TEST(SensorNode, BadInputIsSkippedAndCounted) {
  SensorNode node(test_camera(), SensorNodeOptions{});
  HeatmapFrame f = one_person_frame(5);
  f.persons[0].heat.resize(10);           // inconsistent heatmaps
  f.depth = DepthImage(100, 20, 1, 2.f);  // wrong aspect: depth ignored
  const auto out = node.process(f);
  EXPECT_TRUE(out.poses.persons.empty());
  EXPECT_EQ(node.counters().bad_heatmaps, 1);
  EXPECT_EQ(node.counters().bad_depth, 1);
  // All-NaN depth: persons without depth, no crash.
  HeatmapFrame g = one_person_frame(6);
  g.depth = DepthImage(640, 480, 1, std::numeric_limits<float>::quiet_NaN());
  const auto og = node.process(g);
  ASSERT_EQ(og.poses.persons.size(), 1u);
  EXPECT_EQ(og.poses.persons[0].keypoints[0].depth, 0.0);
  // The CNN path without models or with an empty image: clear errors.
  EXPECT_THROW(node.process(SensorFrame{}), std::invalid_argument);
  SensorFrame rgb;
  rgb.rgb = ImageU8(64, 48, 3);
  EXPECT_THROW(node.process(rgb), std::logic_error);
}

TEST(SensorNode, SemanticCloudWhenSegmentationComes) {
  // Camera 1.5 m above the floor looking horizontally (camera z = world x, y = −world z).
  Camera c = test_camera();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T.translation() = Eigen::Vector3d(0, 0, 1.5);
  c.set_T_world_camera(T);
  SensorNode node(c, SensorNodeOptions{});
  HeatmapFrame f = one_person_frame(5);
  f.segmentation.width = 80;
  f.segmentation.height = 60;
  f.segmentation.num_classes = 16;
  f.segmentation.image_width = 640;
  f.segmentation.image_height = 480;
  f.segmentation.data.assign(std::size_t(16) * 80 * 60, 0.f);
  const auto out = node.process(f);
  ASSERT_TRUE(out.cloud);
  EXPECT_EQ(out.cloud->sensor_id, "cam");
  EXPECT_EQ(out.cloud->stamp, 5);
  EXPECT_FALSE(out.cloud->empty());
  // A wall at 3 m: only its bottom band (world height < 0.13 m, camera y ≈ 1.5 m) is floor.
  int floor = 0;
  for (std::size_t i = 0; i < out.cloud->size(); ++i) {
    const bool is_floor = out.cloud->class_probs(i)[semantic::kFloor] > 0.5f;
    floor += is_floor;
    if (is_floor) {
      EXPECT_NEAR(out.cloud->points[i].y(), 1.5f, 0.131f);
    }
  }
  EXPECT_GT(floor, static_cast<int>(out.cloud->size()) / 40);
  EXPECT_LT(floor, static_cast<int>(out.cloud->size()) / 8);
}

// Fake models for the CNN path: the detector returns fixed boxes, the pose net a person per box.
struct FakeDetector : PersonDetector {
  int calls = 0;
  Detections detect(const ImageU8&) override {
    ++calls;
    Detection d;
    d.box = Eigen::Vector4d(200, 100, 300, 400);
    d.score = 0.9;
    d.cls = semantic::kPerson;
    return {d};
  }
};
struct FakePose : PoseEstimator {
  std::vector<std::size_t> batch_sizes;
  std::vector<JointHeatmaps> estimate(const ImageU8&, const std::vector<Eigen::Vector4d>& boxes) override {
    batch_sizes.push_back(boxes.size());
    std::vector<JointHeatmaps> out;
    for (const auto& b : boxes) out.push_back(test::person_heatmaps(b));
    return out;
  }
};

TEST(SensorNode, DetectorAtItsRateKeypointCropsInBetween) {
  SensorModels m;
  auto det = std::make_unique<FakeDetector>();
  auto pose = std::make_unique<FakePose>();
  FakeDetector* d = det.get();
  FakePose* p = pose.get();
  m.detector = std::move(det);
  m.pose = std::move(pose);
  SensorNode node(test_camera(), SensorNodeOptions{}, std::move(m));
  SensorFrame f;
  f.rgb = ImageU8(640, 480, 3);
  for (int i = 0; i < 31; ++i) {  // 30 Hz for one second
    f.stamp = from_seconds(i / 30.0);
    const auto out = node.process(f);
    ASSERT_EQ(out.poses.persons.size(), 1u) << "frame " << i;
  }
  EXPECT_EQ(d->calls, 1);  // frame 0 only: the next run is due after > 1.0 s
  f.stamp = from_seconds(1.05);
  node.process(f);
  EXPECT_EQ(d->calls, 2);
  EXPECT_EQ(p->batch_sizes.size(), 32u);
}

// Cloud points below 3 cm (true floor) and above 20 cm of the floor, and how many of each are labelled floor.
struct FloorLabels {
  int low = 0, low_floor = 0, high = 0, high_floor = 0;
  double recall() const { return low ? double(low_floor) / low : 0; }
  double false_rate() const { return high ? double(high_floor) / high : 0; }
};

FloorLabels floor_labels(const SemanticCloud& c, const Eigen::Isometry3d& T_true, double floor_z) {
  FloorLabels q;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double z = (T_true * c.points[i].cast<double>()).z() - floor_z;
    const bool floor = argmax(c.class_probs(i)) == semantic::kFloor;
    if (z < 0.03) ++q.low, q.low_floor += floor;
    if (z > 0.20) ++q.high, q.high_floor += floor;
  }
  return q;
}

// The rendered room seen by the bench camera: depth only (the RGB is blank).
struct RenderedRoom {
  sim::RoomScene scene = sim::furnished_room();
  sim::DepthFrame r = sim::render_depth(scene, sim::d455_bench_pose());
  Eigen::Matrix3d K() const {
    Eigen::Matrix3d K;
    K << r.camera.fx, 0, r.camera.cx, 0, r.camera.fy, r.camera.cy, 0, 0, 1;
    return K;
  }
  SensorFrame frame(Stamp stamp) const {
    SensorFrame f;
    f.stamp = stamp;
    f.rgb = ImageU8(r.width, r.height, 3);
    f.depth = DepthImage(r.width, r.height, 1);
    f.depth.data = r.depth;
    return f;
  }
  SensorNode node(const Eigen::Isometry3d& T, const SensorNodeOptions& o) const {
    SensorModels m;
    m.detector = std::make_unique<FakeDetector>();
    m.pose = std::make_unique<FakePose>();
    return SensorNode(Camera("cam", CameraKind::kRgbd, {r.width, r.height}, K(), {}, T), o, std::move(m));
  }
};

SensorNodeOptions segmenter_only_options(const sim::RoomScene& scene) {
  SensorNodeOptions o;
  o.floor_z = scene.room_min.z();
  o.cloud.floor_band = 0;  // no plane override: the labels come from the segmenter
  return o;
}

TEST(SensorNode, DefaultCompositeSegmenterGivesAFloorLabelledCloud) {
  const RenderedRoom room;
  const SensorNodeOptions o = segmenter_only_options(room.scene);
  SensorNode node = room.node(room.r.T_world_camera, o);
  const SensorOutput out = node.process(room.frame(0));
  ASSERT_TRUE(out.cloud.has_value());
  EXPECT_GT(out.timings.segment_ms, 0);
  const FloorLabels q = floor_labels(*out.cloud, room.r.T_world_camera, o.floor_z);
  std::printf(
      "[ measured ] rendered room, segmenter alone: %d of %d points below 3 cm labelled floor, %d of %d above 20 cm\n",
      q.low_floor, q.low, q.high_floor, q.high);
  ASSERT_GT(q.low, 100);
  // Measured 89 %: the misses are floor cells next to furniture edges (normal window crosses the edge).
  EXPECT_GT(q.recall(), 0.85);
  // Measured 0.2 %: chair/table feet whose bilinear sample mixes the floor cell beside them.
  EXPECT_LT(q.false_rate(), 0.01);
}

TEST(SensorNode, NewExtrinsicsMoveTheFloorOfTheFollowingClouds) {
  // Started with the wrong pose (identity), then given the true one: the next cloud's floor is right.
  const RenderedRoom room;
  const SensorNodeOptions o = segmenter_only_options(room.scene);
  SensorNode node = room.node(Eigen::Isometry3d::Identity(), o);
  const SensorOutput before = node.process(room.frame(0));
  ASSERT_TRUE(before.cloud.has_value());
  const FloorLabels wrong = floor_labels(*before.cloud, room.r.T_world_camera, o.floor_z);
  node.set_T_world_camera(room.r.T_world_camera);
  EXPECT_TRUE(node.camera().T_world_camera().isApprox(room.r.T_world_camera));
  const SensorOutput after = node.process(room.frame(from_seconds(1.0)));
  ASSERT_TRUE(after.cloud.has_value());
  const FloorLabels right = floor_labels(*after.cloud, room.r.T_world_camera, o.floor_z);
  std::printf("[ measured ] floor recall with the identity pose %.3f, after set_T_world_camera %.3f\n", wrong.recall(),
              right.recall());
  EXPECT_LT(wrong.recall(), 0.2);
  EXPECT_GT(right.recall(), 0.85);
  EXPECT_LT(right.false_rate(), 0.01);
}

}  // namespace
}  // namespace edgescene::sensor
