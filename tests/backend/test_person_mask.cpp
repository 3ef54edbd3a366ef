// Person points by geometry: cloud points inside a fused person's body are person points, so the
// segmentation's bleeding at silhouettes leaves no remnants in the map (backend/person_mask.hpp).
#include "backend/person_mask.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "backend/backend_node.hpp"
#include "core/semantic_classes.hpp"
#include "pose3d/fixtures.hpp"

namespace edgescene {
namespace {

bool is_person_row(const SemanticCloud& c, std::size_t i) {
  for (int k = 0; k < c.num_classes; ++k)
    if (c.probs[i * c.num_classes + k] != (k == semantic::kPerson ? 1.0f : 0.0f)) return false;
  return true;
}

TEST(PersonMask, PointsInsideTheBodyBecomePersonPointsAndTheRestIsUntouched) {
  const Person3D person = test::standing_person(0, 0);  // hips at y = ±0.10, z = 0.95
  SemanticCloud cloud;
  const std::vector<Eigen::Vector3f> points = {
      {0.0f, 0.0f, 1.20f},   // 0: on the spine
      {0.0f, 0.30f, 0.70f},  // 1: 0.19 m beside the left thigh (hip (0, .1, .95) → knee (.02, .11, .51))
      {0.30f, 0.0f, 1.20f},  // 2: 0.30 m in front of the spine: outside
      {2.0f, 2.0f, 0.0f},    // 3: the floor far away
      {0.0f, 0.11f, 0.00f},  // 4: the floor under the left ankle (0.07 m below it)
      {NAN, 0.0f, 1.0f},     // 5: no point at all
  };
  for (const auto& p : points) cloud.push_back_label(p, semantic::kChair, 0.8f);
  const SemanticCloud before = cloud;
  const std::size_t n = mask_person_points(cloud, Eigen::Isometry3d::Identity(), {person}, semantic::kPerson);
  EXPECT_EQ(n, 3u);
  EXPECT_TRUE(is_person_row(cloud, 0));
  EXPECT_TRUE(is_person_row(cloud, 1));
  EXPECT_TRUE(is_person_row(cloud, 4));
  for (std::size_t i : {2u, 3u, 5u})
    for (int k = 0; k < cloud.num_classes; ++k)
      EXPECT_EQ(cloud.probs[i * cloud.num_classes + k], before.probs[i * cloud.num_classes + k]) << "point " << i;
  EXPECT_EQ(cloud.points.size(), before.points.size()) << "points are relabelled, never removed";
}

TEST(PersonMask, UsesTheSensorPoseOnlyValidJointsAndCanBeDisabled) {
  Person3D person = test::standing_person(3, 0);
  SemanticCloud cloud;
  // A sensor frame shifted by 3 m along x (unrotated): sensor (0, 0, 1.2) is world (3, 0, 1.2).
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(3, 0, 0);
  cloud.push_back_label(Eigen::Vector3f(0, 0, 1.2f), semantic::kWall, 0.9f);      // world (3, 0, 1.2): the spine
  cloud.push_back_label(Eigen::Vector3f(0, 0.11f, 0.3f), semantic::kWall, 0.9f);  // world: the left shin
  SemanticCloud c1 = cloud;
  EXPECT_EQ(mask_person_points(c1, T, {person}, semantic::kPerson), 2u);
  SemanticCloud c2 = cloud;
  EXPECT_EQ(mask_person_points(c2, Eigen::Isometry3d::Identity(), {person}, semantic::kPerson), 0u)
      << "the same points seen from a sensor at the origin lie 3 m away";
  // Legs not estimated: no bone there, so the shin point stays a wall point.
  for (int j : {kLKnee, kRKnee, kLAnkle, kRAnkle}) person.joints[j].conf = 0;
  SemanticCloud c3 = cloud;
  EXPECT_EQ(mask_person_points(c3, T, {person}, semantic::kPerson), 1u);
  EXPECT_FALSE(is_person_row(c3, 1));
  SemanticCloud c4 = cloud;
  EXPECT_EQ(mask_person_points(c4, T, {person}, semantic::kPerson, {.radius = 0}), 0u);
  EXPECT_EQ(mask_person_points(c4, T, {}, semantic::kPerson), 0u);
  EXPECT_EQ(mask_person_points(c4, T, {person}, -1), 0u) << "no person class: nothing to relabel to";
}

TEST(BackendNode, CloudPointsOnATrackedPersonAreNotStoredButTheRoomIs) {
  const Rig rig = test::ring_rig(4, 4.0, 2.5);
  const Person3D truth = test::standing_person(0, 0);
  const Camera& cam0 = rig.cameras[0];
  // A chair-labelled point on the person's chest (what bleeding at the silhouette leaves) and a real
  // chair point 1.5 m away, both in cam0's frame.
  const Eigen::Vector3d chest(0, 0, 1.25), chair(0, 1.5, 0.45);
  auto cloud_at = [&](Stamp stamp) {
    SemanticCloud c;
    c.sensor_id = cam0.id;
    c.stamp = stamp;
    for (const Eigen::Vector3d& w : {chest, chair})
      c.push_back_label((cam0.T_world_camera().inverse() * w).cast<float>(), semantic::kChair, 0.9f);
    return c;
  };
  for (double radius : {0.25, 0.0}) {
    BackendNodeOptions o;
    o.person_mask.radius = radius;
    BackendNode node(rig, o);
    Stamp last = 0;
    std::size_t fused = 0;
    for (int f = 0; f < 5; ++f) {
      pose3d::FrameSet set;
      set.stamp = last = from_seconds(f / 30.0);
      for (const auto& cam : rig.cameras) set.views.push_back(test::project_view(cam, {truth}, set.stamp));
      fused = node.process(set).fused.persons.size();
    }
    ASSERT_EQ(fused, 1u);
    const CloudResult r = node.push(cloud_at(last + from_seconds(0.02)));
    ASSERT_TRUE(r.accepted);
    const bool chest_stored = node.map().occupied(node.map().index_of(chest));
    EXPECT_TRUE(node.map().occupied(node.map().index_of(chair))) << "radius " << radius;
    if (radius > 0) {
      EXPECT_EQ(r.masked_points, 1u);
      EXPECT_FALSE(chest_stored) << "a remnant on the tracked person must not enter the map";
      EXPECT_EQ(r.stats.person_points, 1u);
      // A cloud integrated late (the networked backend works in slices) still finds its stamp's poses.
      for (int f = 5; f < 35; ++f) {
        pose3d::FrameSet set;
        set.stamp = from_seconds(f / 30.0);
        for (const auto& cam : rig.cameras) set.views.push_back(test::project_view(cam, {truth}, set.stamp));
        node.process(set);
      }
      EXPECT_EQ(node.push(cloud_at(last + from_seconds(0.02))).masked_points, 1u) << "1 s of frame sets later";
      // Poses too far from the cloud's stamp are not used: the person may have left.
      const CloudResult late = node.push(cloud_at(from_seconds(34 / 30.0) + from_seconds(1.0)));
      EXPECT_EQ(late.masked_points, 0u);
      EXPECT_TRUE(node.map().occupied(node.map().index_of(chest)));
    } else {
      EXPECT_EQ(r.masked_points, 0u);
      EXPECT_TRUE(chest_stored) << "without the mask the class decides, as in the paper";
    }
  }
}

}  // namespace
}  // namespace edgescene
