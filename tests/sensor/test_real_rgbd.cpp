// Acceptance on a real RGB-D frame: PCL's organised Kinect cloud five_people.pcd (colour + z per pixel)
// through SensorNode with the CNN models; the 2.5D keypoints must agree with the cloud's own points.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "eval/datasets/organised_cloud.hpp"
#include "model_files.hpp"
#include "sensor/centernet_detector.hpp"
#include "sensor/movenet_pose.hpp"
#include "sensor/sensor_node.hpp"
#include "sensor/sensor_node_options.hpp"

namespace edgescene::sensor {
namespace {

TEST(RealRgbd, FivePeopleKeypointDepthsAgreeWithTheCloud) {
  ES_REQUIRE_DATA(pcd_path, "rgbd/pcl-five-people/five_people.pcd");
  ES_REQUIRE_FILE(det_model, test::model_path("centernet"));
  ES_REQUIRE_FILE(pose_model, test::model_path("movenet-lightning"));
  const eval::PointCloudData cloud = eval::read_pcd(pcd_path);
  const eval::OrganisedRgbd rgbd = eval::rgbd_from_organised_cloud(cloud);
  SensorModels models;
  CenterNetOptions det;
  det.model = det_model.string();
  MoveNetOptions pose;
  pose.model = pose_model.string();
  models.detector = std::make_unique<CenterNetDetector>(det);
  models.pose = std::make_unique<MoveNetPose>(pose);
  const SensorNodeOptions options;
  SensorNode node(Camera("kinect", CameraKind::kRgbd, {640, 480}, rgbd.K, {}, Eigen::Isometry3d::Identity()), options,
                  std::move(models));
  SensorFrame f;
  f.camera_id = "kinect";
  f.rgb = rgbd.rgb;
  f.depth = rgbd.depth;
  const SensorOutput out = node.process(f);
  const auto& persons = out.poses.persons;
  std::cerr << "five_people: " << persons.size() << " persons\n";
  EXPECT_GE(persons.size(), 3u);  // five people, two of them mostly hidden behind the others

  const double fx = rgbd.K(0, 0), fy = rgbd.K(1, 1), cx = rgbd.K(0, 2), cy = rgbd.K(1, 2);
  const int r = options.depth.window_radius;
  int with_depth = 0, persons_with_depth = 0;
  for (const Person2D& p : persons) {
    // The visible torso joints of one person lie within 0.5 m in depth (a body, not the background).
    std::vector<double> torso;
    for (int j : {kLShoulder, kRShoulder, kLHip, kRHip})
      if (p.keypoints[j].valid() && p.keypoints[j].depth > 0 &&
          p.keypoints[j].depth_sigma < options.depth.deviation_sigma - 1e-6)
        torso.push_back(p.keypoints[j].depth);
    const double torso_lo = torso.empty() ? 0 : *std::min_element(torso.begin(), torso.end());
    const double torso_hi = torso.empty() ? 0 : *std::max_element(torso.begin(), torso.end());
    EXPECT_LT(torso_hi - torso_lo, 0.5);
    int n = 0;
    for (int j = 0; j < kCocoJoints; ++j) {
      const Keypoint2D& k = p.keypoints[j];
      if (!k.valid() || !(k.depth > 0)) continue;
      ++n;
      if (k.depth_sigma >= options.depth.deviation_sigma - 1e-6) {
        // Pulled to the torso reference by the occlusion heuristic (σ = 0.75 exactly; the logistic σ
        // stays below 0.7496 for conf > 0.3): that reference is a mean or the larger of torso depths.
        EXPECT_GE(k.depth, torso_lo - 1e-6) << joint_name(j);
        EXPECT_LE(k.depth, torso_hi + 1e-6) << joint_name(j);
        continue;
      }
      // The cloud's own points in the keypoint's 5 × 5 window (what the depth was read from, at the
      // same pixel grid: the frame was built from this cloud).
      const int u0 = int(std::lround(k.px.x())), v0 = int(std::lround(k.px.y()));
      double zmin = 1e9, zmax = 0, nearest = 1e9;
      const Eigen::Vector3d X((k.px.x() - cx) / fx * k.depth, (k.px.y() - cy) / fy * k.depth, k.depth);
      for (int v = std::max(0, v0 - r); v <= std::min(479, v0 + r); ++v)
        for (int u = std::max(0, u0 - r); u <= std::min(639, u0 + r); ++u) {
          const Eigen::Vector3f& q = cloud.points[std::size_t(v) * 640 + u];
          if (!q.allFinite() || q.z() < options.depth.min_depth || q.z() > options.depth.max_depth) continue;
          zmin = std::min(zmin, double(q.z()));
          zmax = std::max(zmax, double(q.z()));
          nearest = std::min(nearest, (q.cast<double>() - X).norm());
        }
      // The depth is a quantile of the window's points: inside their range (float → double: 1e-6 m).
      ASSERT_LE(zmin, zmax) << joint_name(j);
      EXPECT_GE(k.depth, zmin - 1e-6) << joint_name(j);
      EXPECT_LE(k.depth, zmax + 1e-6) << joint_name(j);
      // Back-projected with the fitted K, the 2.5D keypoint lies on a cloud point of that window: the
      // point whose z was picked is at most the window's half-diagonal (√2·r px, sub-pixel keypoint
      // +0.5 px) away sideways, i.e. (√2·r + 0.5)·z/f, plus 5 mm for the K fit and float rounding.
      EXPECT_LE(nearest, (std::sqrt(2.0) * r + 0.5) * k.depth / fx + 0.005) << joint_name(j) << " at z " << k.depth;
      // A person in this corridor scene: README z = 1.76–9.76 m for the whole cloud.
      EXPECT_GT(k.depth, 1.5);
      EXPECT_LT(k.depth, 6.0);
    }
    with_depth += n;
    persons_with_depth += n > 0;
  }
  std::cerr << "five_people: " << persons_with_depth << " persons with depth, " << with_depth << " joints with depth\n";
  EXPECT_GE(persons_with_depth, 2);
  EXPECT_GE(with_depth, 15);
}

}  // namespace
}  // namespace edgescene::sensor
