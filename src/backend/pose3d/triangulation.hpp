#pragma once
// Multi-view triangulation of associated detections (docs/reference/original-system.md §4.1, without its bugs):
// confidence-weighted linear DLT per joint in normalised coordinates, outlier-view removal by
// leave-one-out, a robust (Cauchy-weighted) Gauss–Newton refinement of the reprojection error, a 3D
// covariance per joint, and the per-person sanity checks and duplicate merge.
#include <vector>

#include "backend/pose3d/association.hpp"
#include "backend/pose3d/body_model.hpp"
#include "core/person.hpp"
#include "core/rig.hpp"

namespace edgescene::pose3d {

struct TriangulationOptions {
  double max_reprojection = 0.05;  ///< normalised units; above it views are pruned (original 0.05)
  /// px (0 = off): the pruning threshold is also at most this many pixels, converted with the views'
  /// mean focal length — Pose2Sim's view exclusion by reprojection error (its demo: 15 px). 20 px:
  /// measured on the Pose2Sim demo, Shelf and Table 1 (docs/pose.md "Body model"); 15 px cost Shelf.
  double max_reprojection_px = 20;
  double loo_improvement = 0.9;  ///< a leave-one-out subset is taken if its error < 0.9× (original)
  int loo_candidates = 3;        ///< views tried per pruning step: those with the largest residuals (ours)
  int refine_iterations = 1;     ///< Gauss–Newton steps after the DLT (0 = pure DLT as the original)
  /// Robust refinement (ours, not the original's; docs/pose.md "Robust triangulation"): instead of the
  /// least-squares steps above, `robust_iterations` steps of iteratively reweighted least squares on
  /// the Cauchy loss of each view's squared Mahalanobis residual s (its weight: 1 / (1 + s / c²)).
  /// c = 2.385 is the Cauchy loss's textbook constant (95 % efficiency under Gaussian noise, Holland &
  /// Welsch 1977), not a value fitted to our results; 0 = least squares only.
  double robust_scale = 2.385;
  int robust_iterations = 2;  ///< measured on Table 1: 2, 3, 5 and 10 steps agree within the loop's run-to-run spread
  double max_root_distance = 2.0;  ///< m: joints farther from the root are dropped (original)
  double ankle_z_min = -0.5;       ///< m: mean ankle height window in the world frame (original)
  /// Original: 0.95 m, which rejects a person sitting cross-legged on a table: the Pose2Sim demo's
  /// participant at 0.9 m (triangulated ankles 0.93–0.99 m) lost 9–12 of 100 frames to it. 1.2 m admits
  /// ankles up to 0.45 m above a 0.75 m table top (docs/pose.md "Robust triangulation").
  double ankle_z_max = 1.2;
  int min_valid_joints = 10;     ///< publish persons with ≥ 10 joints (intent of the original's "> 9")
  double merge_distance = 0.20;  ///< m: persons closer on average are merged (original)
  double limb_penalty = 0.075;   ///< m: covariance inflation scale for bone-length violations (original)
  double shoulder_width = 0.35, shoulder_width_sigma = 0.15;  ///< original's shoulder check
  /// Compare the bones with the priors scaled to this person's own size (the median bone / prior ratio)
  /// instead of the absolute adult priors: a bone inconsistent with the rest of the body is still a
  /// violation, a child's or a tall adult's whole skeleton is not (the body model's setting).
  bool limb_check_scaled = false;
  /// triangulate_person applies the limb check; false: the caller does (inflate_limb_violations), e.g.
  /// once the person is assigned to a track whose own bone lengths it can be checked against.
  bool limb_check = true;
  /// Against a track's own lengths, deviations up to this many (scaled prior) σ are not violations:
  /// the check then catches a wrong joint, not a real body's frame-to-frame jitter (ours; measured on
  /// the Pose2Sim demo, docs/pose.md "Body model").
  double limb_dead_zone = 3.0;
};

/// Triangulated joint with the views that supported it.
struct JointEstimate {
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Identity();
  double conf = 0;
  double reprojection = 0;  ///< conf-weighted mean error in normalised units
  int views = 0;
};

/// One view's observation of one joint.
struct JointObservation {
  const Camera* camera;
  Eigen::Vector2d xn;
  Eigen::Matrix2d cov;  ///< normalised units
  double conf;
  Eigen::Matrix2d info;  ///< cov⁻¹, computed once by the caller
};
/// An observation with its information matrix filled in.
inline JointObservation make_observation(const Camera* camera, const Eigen::Vector2d& xn, const Eigen::Matrix2d& cov,
                                         double conf) {
  return {camera, xn, cov, conf, cov.inverse()};
}

/// Triangulates one joint from ≥ 2 observations; conf = 0 when it fails.
JointEstimate triangulate_joint(const std::vector<JointObservation>& obs, const TriangulationOptions& options = {});

/// Triangulates every joint of one hypothesis (≥ 2 observations) and applies the per-person checks.
/// Returns a person with score 0 when it fails the checks. `views_used` receives the number of views.
Person3D triangulate_person(const Hypothesis& hyp, const std::vector<PreparedView>& views, const Rig& rig,
                            const TriangulationOptions& options = {});

/// The limb check (docs/reference/original-system.md §4.1): each bone's deviation from its expected
/// length inflates its child joint's covariance by (limb_penalty · deviation / σ)². Expected: `own`
/// (a track's lengths; σ the prior's, scaled alike) when given, else the priors (scaled to the
/// person's size when limb_check_scaled).
void inflate_limb_violations(Person3D& person, const TriangulationOptions& options = {},
                             const BoneLengths* own = nullptr);

/// All hypotheses with ≥ 2 views → checked, merged 3D persons (ids unset).
std::vector<Person3D> triangulate_all(const std::vector<Hypothesis>& hyps, const std::vector<PreparedView>& views,
                                      const Rig& rig, const TriangulationOptions& options = {});

}  // namespace edgescene::pose3d
