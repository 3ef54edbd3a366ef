#pragma once
// Per-view detections in the camera's undistorted normalised coordinates, ready for association and
// triangulation (computed once per frame, shared by all later stages).
#include <Eigen/Core>
#include <array>
#include <vector>

#include "core/camera.hpp"
#include "core/person.hpp"

namespace edgescene::pose3d {

struct PreparedJoint {
  Eigen::Vector2d xn = Eigen::Vector2d::Zero();       ///< undistorted normalised coordinates
  Eigen::Matrix2d cov = Eigen::Matrix2d::Identity();  ///< covariance in normalised units
  double conf = 0;                                    ///< 0 = not usable (missing, low, occluded)
  double depth = 0, depth_sigma = 0;                  ///< camera z (m) and σ, 0 = none
};

struct PreparedPerson {
  std::array<PreparedJoint, kNumJoints> joints{};
  int num_valid = 0;
  double score = 0;
  int source_index = -1;  ///< index into the view's person list
};

struct PreparedView {
  int camera = -1;  ///< rig index
  std::vector<PreparedPerson> persons;
};

struct PrepareOptions {
  double min_joint_conf = 0.30;    ///< docs/reference/original-system.md §4.1: triangulation confidence 0.30
  int min_valid_joints = 6;        ///< detections with fewer usable joints are skipped (original: > 8 of 17,
                                   ///< lowered: partial persons behind furniture still carry information)
  bool derive_neck_midhip = true;  ///< fill Neck/MidHip from shoulders/hips when the detector lacks them
};

/// Normalises one camera's detections. Non-finite keypoints are treated as missing; occluded joints
/// (flagged by feedback or segmentation) are excluded, as the paper prescribes.
PreparedView prepare_view(const PoseView& view, const Camera& camera, int camera_index,
                          const PrepareOptions& options = {});

}  // namespace edgescene::pose3d
