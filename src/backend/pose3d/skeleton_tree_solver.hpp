#pragma once
// Gauss–Newton on the tree-structured skeleton problem (see skeleton_model.hpp): unary position factors
// (whitened by their square-root information) and Cauchy-robust bone-length factors along the
// skeleton tree. Internal to the skeleton model.
#include <Eigen/Core>
#include <array>

#include "core/skeleton.hpp"

namespace edgescene::pose3d {

struct TreeProblem {
  std::array<bool, kNumJoints> active{};
  /// Σ of the unary factors per joint: information Λ and information-weighted mean Λ·m.
  std::array<Eigen::Matrix3d, kNumJoints> info{};
  std::array<Eigen::Vector3d, kNumJoints> info_mean{};
  /// Length and σ (m) of each joint's bone to its parent (unused for the root).
  std::array<double, kNumJoints> length{}, sigma{};
  double cauchy_scale = 2.0;
  int max_iterations = 10;
  double tolerance = 1e-5;  ///< m: stop when no joint moves more (far below triangulation noise)
};

/// Solves in place starting from X; returns false when a step fails (X is then left at the best
/// point found).
bool solve_tree(const TreeProblem& problem, std::array<Eigen::Vector3d, kNumJoints>& X);

/// Parent of each joint in the bone tree (−1 for the root MidHip).
int tree_parent(int joint);
/// Index in bone_priors() of the joint's bone to its parent (−1 for the root).
int tree_bone(int joint);

}  // namespace edgescene::pose3d
