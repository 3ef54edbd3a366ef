// SensorNode's person gate (HumanTrackingOptions: min_valid_joints, min_person_score), measured on
// MoveNet (docs/sensor-inference.md, "Person gate"): a small pedestrian with many moderately
// confident joints is kept; a false positive with a few confident joints is not.
#include <gtest/gtest.h>

#include <algorithm>

#include "heatmap_fixture.hpp"
#include "sensor/sensor_node.hpp"
#include "sensor/sensor_node_options.hpp"

namespace edgescene::sensor {
namespace {

Camera camera() {
  Eigen::Matrix3d K;
  K << 400, 0, 319.5, 0, 400, 239.5, 0, 0, 1;
  return Camera("cam", CameraKind::kRgb, {640, 480}, K, {}, Eigen::Isometry3d::Identity());
}

/// A person whose first `joints` COCO joints peak at exactly `peak` (blob rescaled: the grid need not
/// sample a blob's centre), the rest without heat.
JointHeatmaps partial_person(const Eigen::Vector4d& box, int joints, double peak) {
  JointHeatmaps h = test::person_heatmaps(box, peak);
  const std::size_t plane = std::size_t(h.width) * h.height;
  for (int k = 0; k < joints; ++k) {
    float* p = h.joint(k);
    const float m = *std::max_element(p, p + plane);
    for (std::size_t i = 0; i < plane; ++i) p[i] *= float(peak) / m;
  }
  std::fill(h.heat.begin() + long(joints * plane), h.heat.end(), 0.f);
  return h;
}

HeatmapFrame frame(std::vector<JointHeatmaps> persons) {
  HeatmapFrame f;
  f.camera_id = "cam";
  f.stamp = 1;
  f.image_width = 640;
  f.image_height = 480;
  f.persons = std::move(persons);
  return f;
}

TEST(PersonGate, ManyModerateJointsKeptFewConfidentJointsDropped) {
  const SensorNodeOptions o;
  ASSERT_EQ(o.tracking.min_valid_joints, 5);
  SensorNode node(camera(), o);
  // 17 joints at 0.42: below the original's det_thresh 0.5 (dropped before), a real MoveNet pedestrian.
  // 3 joints at 0.9: a cone or a rock the detector took for a person.
  const auto out = node.process(
      frame({partial_person({100, 100, 140, 220}, 17, 0.42), partial_person({400, 100, 440, 220}, 3, 0.9)}));
  ASSERT_EQ(out.poses.persons.size(), 1u);
  EXPECT_EQ(out.poses.persons[0].num_valid(), 17);
  EXPECT_NEAR(out.poses.persons[0].score, 0.42, 0.01);
  EXPECT_LT(out.poses.persons[0].box[2], 200) << out.poses.persons[0].box.transpose();  // the left one
}

TEST(PersonGate, ThresholdsAreTheOptions) {
  SensorNodeOptions o;
  // Exactly min_valid_joints joints pass, one fewer does not.
  {
    SensorNode node(camera(), o);
    EXPECT_EQ(node.process(frame({partial_person({100, 100, 140, 220}, o.tracking.min_valid_joints, 0.6)}))
                  .poses.persons.size(),
              1u);
    EXPECT_EQ(node.process(frame({partial_person({100, 100, 140, 220}, o.tracking.min_valid_joints - 1, 0.6)}))
                  .poses.persons.size(),
              0u);
  }
  // Mean confidence at or below min_person_score is dropped (0.33 joints are valid: above the 0.30 part threshold).
  {
    SensorNode node(camera(), o);
    EXPECT_EQ(node.process(frame({partial_person({100, 100, 140, 220}, 17, 0.33)})).poses.persons.size(), 0u);
  }
  // The original's gate (det_thresh 0.5, any valid joint) is one option change away.
  o.tracking.min_person_score = 0.5;
  o.tracking.min_valid_joints = 1;
  SensorNode original(camera(), o);
  EXPECT_EQ(original.process(frame({partial_person({100, 100, 140, 220}, 17, 0.42)})).poses.persons.size(), 0u);
  EXPECT_EQ(original.process(frame({partial_person({400, 100, 440, 220}, 3, 0.9)})).poses.persons.size(), 1u);
}

}  // namespace
}  // namespace edgescene::sensor
