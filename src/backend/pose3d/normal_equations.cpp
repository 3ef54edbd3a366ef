#include "backend/pose3d/normal_equations.hpp"

#include <cmath>

#include "backend/pose3d/simd_clones.hpp"

namespace edgescene::pose3d {

namespace {

// Every view's terms, as arrays over the views. Each element is computed with the IEEE operations of
// the one-view form in normal_equations_reference (Eigen's order: rows 0 and 1 of R·X summed left to
// right, row 2 as R₂₀X₀ + (R₂₁X₁ + R₂₂X₂); every other product has two terms), so GCC may vectorise the
// loop without changing a bit. Views behind the camera get garbage terms; the caller skips them.
struct ViewTerms {
  ViewArrays::Column z, r2, H[3][3], g[3];  // r2: |r|² (|r| once the sqrt ran)
};

template <bool kRobust>
ES_INLINE_INTO_CLONES void view_terms(const ViewArrays& v, const Eigen::Vector3d& X, double inv_c2, ViewTerms& out) {
  const double X0 = X[0], X1 = X[1], X2 = X[2];
  for (int i = 0; i < v.n; ++i) {
    const double xc = ((v.R[0][0][i] * X0 + v.R[0][1][i] * X1) + v.R[0][2][i] * X2) + v.t[0][i];
    const double yc = ((v.R[1][0][i] * X0 + v.R[1][1][i] * X1) + v.R[1][2][i] * X2) + v.t[1][i];
    const double zc = (v.R[2][0][i] * X0 + (v.R[2][1][i] * X1 + v.R[2][2][i] * X2)) + v.t[2][i];
    const double iz = 1.0 / zc;
    const double nx = xc * iz, ny = yc * iz;
    const double rx = nx - v.xn[0][i], ry = ny - v.xn[1][i];
    const double i00 = v.info[0][0][i], i01 = v.info[0][1][i], i10 = v.info[1][0][i], i11 = v.info[1][1][i];
    double J[2][3], JtW[3][2];
    for (int c = 0; c < 3; ++c) {
      J[0][c] = iz * (v.R[0][c][i] - nx * v.R[2][c][i]);
      J[1][c] = iz * (v.R[1][c][i] - ny * v.R[2][c][i]);
    }
    for (int k = 0; k < 3; ++k) {
      JtW[k][0] = J[0][k] * i00 + J[1][k] * i10;
      JtW[k][1] = J[0][k] * i01 + J[1][k] * i11;
    }
    if constexpr (kRobust) {
      const double w = 1.0 / (1.0 + (rx * (i00 * rx + i01 * ry) + ry * (i10 * rx + i11 * ry)) * inv_c2);
      for (auto& row : JtW) row[0] *= w, row[1] *= w;
    }
    for (int k = 0; k < 3; ++k) {
      for (int c = 0; c < 3; ++c) out.H[k][c][i] = JtW[k][0] * J[0][c] + JtW[k][1] * J[1][c];
      out.g[k][i] = JtW[k][0] * rx + JtW[k][1] * ry;
    }
    out.z[i] = zc;
    out.r2[i] = rx * rx + ry * ry;
  }
}

}  // namespace

ES_AVX2_CLONES void ViewArrays::finish() {
  // The DLT's rows x·R₂ − R_k, b = −(x·t_z − t_k), weighted conf² / (|a|² + b²) (Eigen's order: |a|²
  // summed left to right, each outer-product term (s·a_r)·a_c).
  for (int i = 0; i < n; ++i) {
    const double w2 = conf[i] * conf[i];
    for (int k = 0; k < 2; ++k) {
      const double x = xn[k][i];
      const double a[3] = {x * R[2][0][i] - R[k][0][i], x * R[2][1][i] - R[k][1][i], x * R[2][2][i] - R[k][2][i]};
      const double b = -(x * t[2][i] - t[k][i]);
      const double s = w2 / (((a[0] * a[0] + a[1] * a[1]) + a[2] * a[2]) + b * b);
      for (int r = 0; r < 3; ++r) {
        const double sa = s * a[r];
        for (int c = 0; c < 3; ++c) dlt_AtA[k][r][c][i] = sa * a[c];
        dlt_Atb[k][r][i] = sa * b;
      }
    }
  }
}

bool ViewArrays::assign(const std::vector<JointObservation>& obs) {
  clear();
  if (obs.size() > kMaxViews) return false;
  for (const JointObservation& o : obs) add(*o.camera, o.xn, o.info, o.conf);
  finish();
  return true;
}

int dlt_normal_equations(const ViewArrays& v, const char* use, Eigen::Matrix3d* AtA_out, Eigen::Vector3d* Atb_out) {
  double AtA[3][3] = {}, Atb[3] = {};  // in registers, added in view order as the reference does
  int n = 0;
  for (int i = 0; i < v.n; ++i) {
    if (!use[i]) continue;
    for (int k = 0; k < 2; ++k)
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) AtA[r][c] += v.dlt_AtA[k][r][c][i];
        Atb[r] += v.dlt_Atb[k][r][i];
      }
    ++n;
  }
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) (*AtA_out)(r, c) = AtA[r][c];
    (*Atb_out)[r] = Atb[r];
  }
  return n;
}

int dlt_normal_equations_reference(const std::vector<JointObservation>& obs, const char* use, Eigen::Matrix3d* AtA,
                                   Eigen::Vector3d* Atb) {
  AtA->setZero();
  Atb->setZero();
  int n = 0;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    if (!use[i]) continue;
    const Camera& cam = *obs[i].camera;
    const Eigen::Matrix3d& R = cam.R_camera_world();
    const Eigen::Vector3d& t = cam.t_camera_world();
    const double w2 = obs[i].conf * obs[i].conf;
    for (int k = 0; k < 2; ++k) {
      const double x = obs[i].xn[k];
      const Eigen::RowVector3d a = x * R.row(2) - R.row(k);
      const double b = -(x * t.z() - t[k]);
      const double s = w2 / (a.squaredNorm() + b * b);
      AtA->noalias() += s * a.transpose() * a;
      Atb->noalias() += s * a.transpose() * b;
    }
    ++n;
  }
  return n;
}

ES_AVX2_CLONES NormalEquations normal_equations(const ViewArrays& v, const char* use, const Eigen::Vector3d& X,
                                                double inv_c2) {
  ViewTerms terms;
  if (inv_c2 > 0)
    view_terms<true>(v, X, inv_c2, terms);
  else
    view_terms<false>(v, X, inv_c2, terms);
  // |r| by Eigen's vectorised sqrt (std::sqrt's errno path would keep the loop above scalar).
  Eigen::Map<Eigen::ArrayXd> r2(terms.r2.data(), v.n);
  r2 = r2.sqrt();
  // Added in view order, as the reference does, in locals (registers) rather than through memory.
  double H[3][3] = {}, g[3] = {}, sum = 0, wsum = 0;
  for (int i = 0; i < v.n; ++i) {
    if (!use[i]) continue;
    wsum += v.conf[i];
    if (terms.z[i] <= 1e-6) {
      sum += v.conf[i];
      continue;
    }
    sum += v.conf[i] * terms.r2[i];
    for (int k = 0; k < 3; ++k) {
      for (int c = 0; c < 3; ++c) H[k][c] += terms.H[k][c][i];
      g[k] += terms.g[k][i];
    }
  }
  NormalEquations ne;
  for (int k = 0; k < 3; ++k) {
    for (int c = 0; c < 3; ++c) ne.H(k, c) = H[k][c];
    ne.g[k] = g[k];
  }
  ne.sum = sum;
  ne.wsum = wsum;
  return ne;
}

NormalEquations normal_equations_reference(const std::vector<JointObservation>& obs, const char* use,
                                           const Eigen::Vector3d& X, double inv_c2) {
  NormalEquations ne;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    if (!use[i]) continue;
    const Camera& cam = *obs[i].camera;
    const Eigen::Vector3d Xc = cam.to_camera(X);
    ne.wsum += obs[i].conf;
    if (Xc.z() <= 1e-6) {
      ne.sum += obs[i].conf;  // error 1 behind the camera, as the pruning counts it
      continue;
    }
    const double iz = 1.0 / Xc.z();
    const Eigen::Vector2d n = Xc.head<2>() * iz;
    const Eigen::Vector2d r = n - obs[i].xn;
    ne.sum += obs[i].conf * r.norm();
    // ∂π/∂X = (1/z) [R₀ − n_x R₂; R₁ − n_y R₂] (rows of R_camera_world).
    const Eigen::Matrix3d& R = cam.R_camera_world();
    Eigen::Matrix<double, 2, 3> J;
    J.row(0) = iz * (R.row(0) - n.x() * R.row(2));
    J.row(1) = iz * (R.row(1) - n.y() * R.row(2));
    Eigen::Matrix<double, 3, 2> JtW = J.transpose() * obs[i].info;
    if (inv_c2 > 0) JtW *= 1.0 / (1.0 + r.dot(obs[i].info * r) * inv_c2);
    ne.H.noalias() += JtW * J;
    ne.g.noalias() += JtW * r;
  }
  return ne;
}

}  // namespace edgescene::pose3d
