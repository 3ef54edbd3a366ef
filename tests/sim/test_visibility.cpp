#include <gtest/gtest.h>

#include <algorithm>

#include "core/look_at.hpp"
#include "core/semantic_classes.hpp"
#include "sim/scene_raycaster.hpp"
#include "sim/virtual_network.hpp"

namespace edgescene::sim {
namespace {

TEST(Visibility, AJointBehindAWallIsHidden) {
  const Box wall{{4.9, 0, 0}, {5.1, 10, 3}, semantic::kWall};
  const SceneRaycaster scene({10, 10, 3}, {wall});
  const Eigen::Vector3d cam(1, 5, 2.5);
  EXPECT_TRUE(scene.blocked(cam, {8, 5, 1.0}, -1));            // behind the wall
  EXPECT_FALSE(scene.blocked(cam, {4, 5, 1.0}, -1));           // in front of it
  EXPECT_FALSE(scene.blocked(cam, {4.9 - 0.01, 5, 1.0}, -1));  // on its surface: not hidden by it
}

TEST(Visibility, OtherBodiesHideButOnesOwnDoesNot) {
  SceneRaycaster scene({10, 10, 3}, {});
  BodyVolume a, b;
  a.parts.push_back({{3, 5, 0.2}, {3, 5, 1.6}, 0.2});
  a.center = {3, 5, 0.9}, a.radius = 0.95;
  b.parts.push_back({{6, 5, 0.2}, {6, 5, 1.6}, 0.2});
  b.center = {6, 5, 0.9}, b.radius = 0.95;
  scene.set_bodies({a, b});
  const Eigen::Vector3d cam(1, 5, 1.0), joint_b(6, 5, 1.0);
  EXPECT_EQ(scene.blocker(cam, joint_b, 1), 0);       // body 0 stands between
  EXPECT_EQ(scene.blocker(cam, {3, 5, 1.0}, 0), -1);  // own body ignored
}

// The network's per-joint visibility: a full-height partition between the camera and everyone.
TEST(Visibility, NetworkMarksPeopleBehindAPartitionOccluded) {
  const std::string scene_text = R"(
hall: {size: [10, 12, 3]}
lanes: {x: [3, 7], y: [9, 10.5]}
objects:
  - {name: partition, class: wall, min: [0, 6.0, 0], max: [10, 6.2, 3]}
)";
  for (bool with_partition : {true, false}) {
    HallScene scene =
        parse_hall_scene(with_partition ? scene_text : scene_text.substr(0, scene_text.find("objects")), "t");
    Eigen::Matrix3d K;
    K << 300, 0, 319.5, 0, 300, 239.5, 0, 0, 1;
    Rig rig;
    rig.cameras.emplace_back("c0", CameraKind::kRgb, Eigen::Vector2i(640, 480), K, Distortion{},
                             look_at({5, 0.3, 2.6}, {5, 9.5, 1.0}));
    VirtualNetworkOptions o;
    o.people.persons = 3;
    o.thermal = false;
    VirtualSensorNetwork net(scene, rig, {}, o);
    long visible = 0, occluded = 0;
    for (int k = 0; k < 20; ++k) {
      const SimFrame f = net.step();
      for (const auto& p : f.views[0].truth)
        for (auto v : p.vis) visible += v == JointVisibility::kVisible, occluded += v == JointVisibility::kOccluded;
    }
    if (with_partition) {
      EXPECT_EQ(visible, 0);
      EXPECT_GT(occluded, 100);
    } else {
      EXPECT_GT(visible, 100);
    }
  }
}

}  // namespace
}  // namespace edgescene::sim
