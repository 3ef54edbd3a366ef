#pragma once
// Semantic-map class accuracy against a known scene: the share of occupied voxels whose class is one
// of the classes of the scene surfaces within a tolerance of the voxel (a voxel where a table leg meets
// the floor is right as either). A voxel with no scene surface near it (a phantom, e.g. left by a
// person) counts as wrong. Prior voxels are reported apart as well: they come from the floor plan,
// not from the sensors.
#include <Eigen/Core>
#include <functional>
#include <vector>

namespace edgescene::eval {

struct LabelledVoxel {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< voxel centre or point mean (m)
  int cls = -1;
  bool prior = false;
};

/// Classes of the scene surfaces near a point (empty when none is near).
using SurfaceClasses = std::function<std::vector<int>(const Eigen::Vector3d&)>;

struct MapAccuracy {
  long voxels = 0, correct = 0;                                                ///< all occupied voxels
  long observed = 0, observed_correct = 0;                                     ///< non-prior voxels only
  long phantom = 0;                                                            ///< voxels with no scene surface near
  double accuracy() const { return voxels ? 100.0 * correct / voxels : 0.0; }  ///< %
  double observed_accuracy() const { return observed ? 100.0 * observed_correct / observed : 0.0; }  ///< %
};

MapAccuracy map_class_accuracy(const std::vector<LabelledVoxel>& voxels, const SurfaceClasses& truth);

}  // namespace edgescene::eval
