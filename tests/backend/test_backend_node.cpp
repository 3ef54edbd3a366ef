#include "backend/backend_node.hpp"

#include <gtest/gtest.h>

#include "backend/map/prior_map.hpp"
#include "core/look_at.hpp"

namespace edgescene {
namespace {

Rig one_camera_rig() {
  Eigen::Matrix3d K;
  K << 400, 0, 320, 0, 400, 240, 0, 0, 1;
  Rig rig;
  rig.cameras.emplace_back("cam0", CameraKind::kRgbd, Eigen::Vector2i(640, 480), K, Distortion{},
                           look_at(Eigen::Vector3d(0, 0, 2.5), Eigen::Vector3d(3, 0, 0.5)));
  return rig;
}

}  // namespace

TEST(BackendNode, CloudsGoIntoTheMapAtTheSensorPoseAndBadCloudsAreCounted) {
  BackendNode node(one_camera_rig());
  SemanticCloud cloud;
  cloud.sensor_id = "cam0";
  // A point 2 m in front of the camera (camera z axis), labelled chair.
  cloud.push_back_label(Eigen::Vector3f(0, 0, 2), semantic::kChair, 0.9f);
  const CloudResult r = node.push(cloud);
  ASSERT_TRUE(r.accepted);
  EXPECT_EQ(r.stats.points_fused, 1u);
  const Eigen::Vector3d world = node.rig().cameras[0].to_world(Eigen::Vector3d(0, 0, 2));
  EXPECT_TRUE(node.map().occupied(node.map().index_of(world)));

  SemanticCloud stranger = cloud;
  stranger.sensor_id = "nobody";
  EXPECT_FALSE(node.push(stranger).accepted);
  SemanticCloud broken = cloud;
  broken.probs.pop_back();
  EXPECT_FALSE(node.push(broken).accepted);
  EXPECT_EQ(node.rejected_clouds(), 2);
}

TEST(BackendNode, StartsFromThePriorMap) {
  map::VoxelMap prior;
  const std::vector<Eigen::Vector3f> wall{{5.f, 0.f, 1.f}};
  map::add_prior(prior, wall);
  BackendNode node(one_camera_rig(), {}, &prior);
  ASSERT_EQ(node.map().size(), 1u);
  const auto update = node.map_update(0);
  ASSERT_TRUE(update);
  ASSERT_EQ(update->voxels.size(), 1u);
  EXPECT_TRUE(update->voxels[0].prior);
  EXPECT_FALSE(node.map_update(1));  // ≤ 1 Hz
}

}  // namespace edgescene
