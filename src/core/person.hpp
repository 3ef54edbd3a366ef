#pragma once
// Message-independent person types: what sensors send (2.5D poses) and what the backend fuses (3D).
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "core/skeleton.hpp"
#include "core/stamp.hpp"

namespace edgescene {

/// One 2D keypoint as a sensor reports it (pixels of the undistorted-or-raw image the rig describes).
struct Keypoint2D {
  Eigen::Vector2d px = Eigen::Vector2d::Zero();
  double conf = 0;                                    ///< 0 = missing
  Eigen::Matrix2d cov = Eigen::Matrix2d::Identity();  ///< pixel covariance (px²)
  double depth = 0;                                   ///< camera z (m) from RGB-D; 0 = none
  double depth_sigma = 0;                             ///< σ of depth (m)
  bool occluded = false;                              ///< flagged occluded (by feedback or segmentation)
  bool valid() const { return conf > 0; }
};

/// One detected person in one view. Joint slots follow `Joint`; Neck/MidHip may be empty.
struct Person2D {
  std::array<Keypoint2D, kNumJoints> keypoints{};
  double score = 0;                               ///< mean confidence of the valid joints
  Eigen::Vector4d box = Eigen::Vector4d::Zero();  ///< x0 y0 x1 y1 (px)
  int track_id = -1;                              ///< id from feedback, if any
  int num_valid() const;
  void update_score_and_box();
};

/// All persons seen by one camera in one frame (the sensor's Pose25DList).
struct PoseView {
  std::string camera_id;
  Stamp stamp = 0;
  double feedback_delay = -1;  ///< measured round-trip delay (s) if feedback was used, else −1
  std::vector<Person2D> persons;
};

/// One fused 3D joint.
struct Joint3D {
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Identity() * 0.01;
  double conf = 0;          ///< 0 = not estimated
  bool carried = false;     ///< filled in from the track's prediction, not measured in this frame
  int views = 0;            ///< cameras that triangulated it (0 = unknown or carried)
  double reprojection = 0;  ///< its triangulation's mean reprojection error, normalised units
  bool valid() const { return conf > 0; }
};

/// One fused 3D person.
struct Person3D {
  int id = -1;
  double score = 0;
  int views = 0;  ///< cameras whose detections formed this estimate (0 = unknown)
  std::array<Joint3D, kNumJoints> joints{};
  int num_valid() const;
  /// Mean distance (m) over joints valid in both; +inf when none are shared.
  double mean_distance(const Person3D& other) const;
};

/// The backend's fused estimate at one instant.
struct Persons3D {
  Stamp stamp = 0;
  std::vector<Person3D> persons;
};

}  // namespace edgescene
