#pragma once
// The linear systems of one joint's triangulation (triangulation.cpp) over all its views, the DLT's and
// the Gauss–Newton step's: the per-view terms computed for every view in one vectorisable pass over a
// structure-of-arrays copy of the observations, then added in view order. Bit-identical to adding the
// views one at a time (the *_reference forms), at a fraction of the instructions.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "backend/pose3d/triangulation.hpp"

namespace edgescene::pose3d {

/// Σ over the used views of w Jᵀ Σ⁻¹ J and w Jᵀ Σ⁻¹ r at a point, and the conf-weighted error sums.
struct NormalEquations {
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  double sum = 0, wsum = 0;  ///< Σ conf · |r| (a view behind the camera counts 1) and Σ conf
  double error() const { return wsum > 0 ? sum / wsum : 1e9; }
};

/// One joint's observations as arrays over the views: camera, its rotation and translation,
/// normalised point, information matrix, confidence.
struct ViewArrays {
  static constexpr int kMaxViews = 64;  ///< more views than any rig we know (Panoptic HD: 31)
  using Column = std::array<double, kMaxViews>;
  /// false (and unusable) when there are more than kMaxViews observations.
  bool assign(const std::vector<JointObservation>& obs);
  /// The same filled view by view, straight from the caller's data (no JointObservation vector):
  /// clear(), add() for each of at most kMaxViews views, then finish().
  void clear() { n = 0; }
  void add(const Camera& camera, const Eigen::Vector2d& point, const Eigen::Matrix2d& information, double confidence);
  void finish();  ///< the DLT terms
  int n = 0;
  std::array<const Camera*, kMaxViews> camera;
  Column R[3][3], t[3], xn[2], info[2][2], conf;
  Column dlt_AtA[2][3][3], dlt_Atb[2][3];  ///< each view's DLT terms, rows x and y (they do not depend on X)
};

inline void ViewArrays::add(const Camera& cam, const Eigen::Vector2d& point, const Eigen::Matrix2d& information,
                            double confidence) {
  const int i = n++;
  camera[i] = &cam;
  const Eigen::Matrix3d& Rc = cam.R_camera_world();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R[r][c][i] = Rc(r, c);
    t[r][i] = cam.t_camera_world()[r];
  }
  for (int r = 0; r < 2; ++r) {
    xn[r][i] = point[r];
    for (int c = 0; c < 2; ++c) info[r][c][i] = information(r, c);
  }
  conf[i] = confidence;
}

/// The confidence-weighted DLT's normal equations over the views with use[i] != 0 (use: one entry per
/// view); returns their number.
int dlt_normal_equations(const ViewArrays& views, const char* use, Eigen::Matrix3d* AtA, Eigen::Vector3d* Atb);
/// The same, one view at a time (the reference form; any number of views).
int dlt_normal_equations_reference(const std::vector<JointObservation>& obs, const char* use, Eigen::Matrix3d* AtA,
                                   Eigen::Vector3d* Atb);

/// The system at X over the views with use[i] != 0; inv_c2 > 0: Cauchy-reweighted (1 / c²).
NormalEquations normal_equations(const ViewArrays& views, const char* use, const Eigen::Vector3d& X, double inv_c2);
/// The same, one view at a time (the reference form; any number of views).
NormalEquations normal_equations_reference(const std::vector<JointObservation>& obs, const char* use,
                                           const Eigen::Vector3d& X, double inv_c2);

}  // namespace edgescene::pose3d
