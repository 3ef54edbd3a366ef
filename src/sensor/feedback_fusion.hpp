#pragma once
// Semantic feedback on the sensor (paper §3.1, docs/reference/original-system.md §3.5–3.6): the backend's reprojected
// skeletons are associated with the current person crops, rendered as heatmaps in each crop's grid and
// fused with the network's heatmaps, H' = H + a·F + b·H⊙F; joints the backend flags occluded replace
// the detection and are flagged; feedback persons that are mostly occluded are re-added.
#include <Eigen/Core>
#include <vector>

#include "core/feedback.hpp"
#include "core/person.hpp"
#include "sensor/heatmap_decoder.hpp"
#include "sensor/joint_heatmaps.hpp"

namespace edgescene::sensor {

struct FeedbackFusionOptions {
  double min_iou = 0.40;  ///< reject pairs below (docs/reference/original-system.md §3.5 fb_min_iou)
  double max_delay =
      1.0;  ///< s; feedback valid when 0 ≤ stamp − fb stamp < 1.0 (docs/reference/original-system.md §3.5)
  double sigma0 = 1.5;    ///< grid cells; added isotropic σ and peak scale (docs/reference/original-system.md §3.5)
  double sigma_max = 10;  ///< grid cells; peak = σ0 / min(σ_max, √λ_max) (docs/reference/original-system.md §3.5)
  double w_add = 0.056256;  ///< /wfb_add (docs/reference/original-system.md §3.5)
  double w_mul = 0.876241;  ///< /wfb_mul (docs/reference/original-system.md §3.5)
  double occluded_person_fraction =
      0.5;  ///< unassigned feedback with n_occ/n_valid above is re-added (docs/reference/original-system.md §3.5)
  /// Ours, off by default (the paper decodes the fused heatmap): the fused peak picks the joint's mode,
  /// the network's own heatmap gives its position and covariance (localise_on_own_heatmaps). Measured
  /// in the simulated hall (docs/decisions.md): MPJPE −0.9 to −4.5 mm on three seeds, but more ID switches and a higher
  /// reprojection error, so it is an option.
  bool localise_on_own_heatmap = false;
  double a() const { return w_add / (1 - w_add - w_mul); }  ///< ≈ 0.833
  double b() const { return w_mul / (1 - w_add - w_mul); }  ///< ≈ 12.98
};

/// Feedback person assigned to each box (index into feedback.persons, −1 = none): Hungarian on
/// 1 − IoU, pairs with IoU < min_iou rejected.
std::vector<int> associate_feedback(const std::vector<Eigen::Vector4d>& boxes, const Feedback& feedback,
                                    const FeedbackFusionOptions& options = {});

/// The feedback heatmaps of one person in the grid of `grid` (its size and grid_to_image):
/// kCocoJoints × height × width, a full-covariance Gaussian per valid feedback joint.
std::vector<float> render_feedback_heatmaps(const FeedbackPerson& person, const JointHeatmaps& grid,
                                            const FeedbackFusionOptions& options = {});

/// H ← H + a·F + b·H⊙F, per joint channel that has feedback; sets track_id.
void fuse_feedback(JointHeatmaps& heatmaps, const FeedbackPerson& person, const FeedbackFusionOptions& options = {});

/// After decoding the fused heatmaps into `person`: every valid joint whose fused peak lies on the
/// network's own blob of that joint (own heat there ≥ half of the own peak found around it) takes
/// the own heatmap's sub-cell peak and covariance; its fused confidence stays. The feedback then
/// chooses between modes (a collapsed estimate and the true joint) without pulling the position of
/// every view towards the same prediction, which would make the views' errors correlated. Returns
/// how many joints moved. `own` is the crop's heatmaps before fusion (same grid).
int localise_on_own_heatmaps(Person2D& person, const JointHeatmaps& own, const HeatmapDecoderOptions& decoder = {});

/// Joints the feedback flags occluded take its pixel and covariance and the occluded flag (they keep
/// the feedback score as confidence for display; occluded joints are never triangulated). Returns
/// how many were replaced.
int apply_occlusion(Person2D& person, const FeedbackPerson& feedback);

/// True for an unassigned feedback person that should be re-added (n_occluded / n_valid > fraction).
bool mostly_occluded(const FeedbackPerson& person, const FeedbackFusionOptions& options = {});

/// A re-added fully occluded person: every valid feedback joint, flagged occluded; score 0.
Person2D occluded_person(const FeedbackPerson& person);

/// Mean confidence of the valid, non-occluded joints (the person score the sensor reports).
double visible_score(const Person2D& person);

}  // namespace edgescene::sensor
