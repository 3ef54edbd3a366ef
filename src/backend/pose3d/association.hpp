#pragma once
// Cross-view association of per-view person detections: Tanke & Gall's iterative greedy matching with
// the symmetric epipolar distance, the depth-constrained segment factor for views with keypoint depth,
// Hungarian assignment where hypotheses compete, and a veto for inconsistent hypotheses
// (docs/reference/original-system.md §4.1).
#include <utility>
#include <vector>

#include "backend/pose3d/epipolar_geometry.hpp"
#include "backend/pose3d/prepared_view.hpp"

namespace edgescene::pose3d {

struct AssociationOptions {
  double max_epipolar = 0.045;       ///< normalised units (≈ px / f); launch value of the original
  double min_joint_conf = 0.30;      ///< joints below are not compared (original)
  double depth_min_halfwidth = 0.5;  ///< m: depth interval ± max(0.5, σ) (original)
  double depth_factor_max = 1000;    ///< cap of the exponential depth factor (original)
  double depth_factor_scale = 0.9;   ///< a depth-consistent match costs ≤ 0.9× (original)
  bool use_depth = true;             ///< the depth-constrained segment (paper Table 1, last row)
  int max_cost_observations = 3;     ///< compare a hypothesis through its 3 best-scored observations only
                                     ///< (ours: bounds the cost at many cameras; Shelf PCP unchanged)
  double early_reject_factor = 2.0;  ///< infeasible at once if the best observation's one-sided epipolar
                                     ///< distance exceeds 2× max_epipolar (ours: skips most wrong pairs;
                                     ///< Shelf PCP and bench MPJPE unchanged from 3× to 1.5×)
  double veto_min_score = 0.5;       ///< a disagreeing observation votes only if its score > 0.5 (original)
};

/// One 3D person hypothesis: (view index into the PreparedView list, person index in that view).
struct Hypothesis {
  std::vector<std::pair<int, int>> observations;
};

/// Cost of adding detection `det` of view `dv` to hypothesis `hyp`; `veto` set when the hypothesis'
/// observations disagree with it.
double association_cost(const Hypothesis& hyp, const std::vector<PreparedView>& views, int dv, int det,
                        const EpipolarGeometry& geometry, const AssociationOptions& options, bool* veto);

/// Associates the detections of all views. Returns every hypothesis, including single-view ones.
std::vector<Hypothesis> associate(const std::vector<PreparedView>& views, const EpipolarGeometry& geometry,
                                  const AssociationOptions& options = {});

}  // namespace edgescene::pose3d
