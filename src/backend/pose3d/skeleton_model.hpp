#pragma once
// Skeleton model: refines one triangulated person with bone-length priors (paper §3.5 / RSS 2021: a
// factor graph per person and frame). Solved with Ceres: unary factors from the triangulation
// covariance, range factors on the bones with a robust loss, and optionally a temporal factor towards
// the track's constant-velocity prediction. Joints the track knew but this frame missed are carried
// (with low confidence) so that limbs stay complete through short dropouts.
//
// Two solvers minimise the same cost. The default exploits that the bone graph is a tree (rooted at
// MidHip): each Gauss–Newton step is solved exactly by block elimination from the leaves in O(joints),
// with iteratively reweighted Cauchy weights — about 20× faster than Ceres on these 19-joint problems
// (measured: docs/pose.md), which matters at 20 cameras × 8 persons within 1 ms. Ceres stays as the
// reference implementation and the tests check that both agree.
#include <optional>

#include "backend/pose3d/body_model.hpp"
#include "core/person.hpp"

namespace edgescene::pose3d {

enum class SkeletonSolver { kTreeGaussNewton, kCeres };

struct SkeletonModelOptions {
  bool enabled = true;
  SkeletonSolver solver = SkeletonSolver::kTreeGaussNewton;
  double bone_loss_scale = 2.0;  ///< Cauchy scale on normalised bone residuals (robust: outlier joints)
  bool temporal = true;          ///< temporal factor towards the prediction (measured: helps on Shelf)
  double temporal_sigma = 0.08;  ///< m: σ of the temporal factor per joint (when the prior has no motion covariance)
  double carry_max_age = 0.5;    ///< s: carry a missing joint from the track for at most this long
  double carry_sigma = 0.10;     ///< m: σ of a carried joint's prior (original's fallback σ)
  double carried_conf = 0.05;    ///< confidence of carried joints (< any measured one)
  int max_iterations = 5;        ///< measured: within 0.03 mm of the converged solution on noisy persons
  /// Ground contact (ours, not in the paper): a soft height factor on each ankle, as people stand, walk
  /// and sit on the floor. Seen by cameras at a low elevation (across a hall), a triangulated ankle is
  /// uncertain mostly along the viewing rays, which are nearly horizontal; its height pins the point on
  /// the ray (docs/pose.md "Ground contact"). Only ankles whose triangulated height is within
  /// [floor_gate_below, floor_gate_above] of the prior get it (a person on a stepladder does not).
  bool ground_contact = true;
  double floor_z = 0.0;        ///< m: world floor height (z up; the original assumes 0 as well)
  double ankle_height = 0.08;  ///< m: ankle joint centre above the floor with the foot down (≈ malleolus height)
  double ankle_height_sigma = 0.10;  ///< m: covers the swing phase of walking (the ankle lifts ≲ 0.2 m)
  double floor_gate_below = 0.3, floor_gate_above = 0.5;  ///< m around ankle_height
};

/// The track state the skeleton model is warm-started from.
struct SkeletonPrior {
  Person3D predicted;                    ///< track's prediction at the current stamp
  std::array<double, kNumJoints> age{};  ///< s since each joint was last measured
  /// predicted's joint covariances come from the track's motion filter (tracker.hpp): the temporal
  /// factor takes them instead of temporal_sigma.
  bool motion_covariance = false;
  /// The bone factors' lengths (the track's body model); null = the absolute priors.
  const BoneLengths* bones = nullptr;
};

/// Refines `measured` in place. Returns false (leaving it unchanged) if the solver fails.
bool refine_skeleton(Person3D& measured, const SkeletonPrior* prior, const SkeletonModelOptions& options = {});

}  // namespace edgescene::pose3d
