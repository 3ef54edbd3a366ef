#include "backend/pose3d/skeleton_tree_solver.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "backend/pose3d/simd_clones.hpp"

namespace edgescene::pose3d {

namespace {

struct Tree {
  std::array<int, kNumJoints> parent;
  std::array<int, kNumJoints> bone{};  ///< the edge to the parent (index in bone_priors())
  std::array<int, kNumJoints> order;   ///< deepest joints first (leaves before parents)
  Tree() {
    parent.fill(-1);
    bone.fill(-1);
    const auto priors = bone_priors();
    for (int i = 0; i < static_cast<int>(priors.size()); ++i) {
      parent[priors[i].b] = priors[i].a;
      bone[priors[i].b] = i;
    }
    std::array<int, kNumJoints> depth{};
    for (int j = 0; j < kNumJoints; ++j)
      for (int p = parent[j]; p >= 0; p = parent[p]) ++depth[j];
    for (int j = 0; j < kNumJoints; ++j) order[j] = j;
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return depth[a] > depth[b]; });
  }
};

const Tree& tree() {
  static const Tree t;
  return t;
}

ES_INLINE_INTO_CLONES double cost(const TreeProblem& P, const std::array<Eigen::Vector3d, kNumJoints>& X) {
  const Tree& T = tree();
  const double c2 = P.cauchy_scale * P.cauchy_scale;
  double f = 0;
  for (int j = 0; j < kNumJoints; ++j) {
    if (!P.active[j]) continue;
    // ½ (X − m)ᵀ Λ (X − m) up to a constant: ½ XᵀΛX − Xᵀ(Λm).
    f += 0.5 * X[j].dot(P.info[j] * X[j]) - X[j].dot(P.info_mean[j]);
    const int p = T.parent[j];
    if (p < 0 || !P.active[p]) continue;
    const double r = ((X[j] - X[p]).norm() - P.length[j]) / P.sigma[j];
    f += 0.5 * c2 * std::log1p(r * r / c2);
  }
  return f;
}

}  // namespace

int tree_parent(int joint) { return tree().parent[joint]; }
int tree_bone(int joint) { return tree().bone[joint]; }

ES_AVX2_CLONES bool solve_tree(const TreeProblem& P, std::array<Eigen::Vector3d, kNumJoints>& X) {
  const Tree& T = tree();
  const double c2 = P.cauchy_scale * P.cauchy_scale;
  std::array<Eigen::Matrix3d, kNumJoints> D, O;  // diagonal blocks; O[j] = block (j, parent)
  std::array<Eigen::Vector3d, kNumJoints> b;     // right-hand side (−gradient)
  std::array<Eigen::Matrix3d, kNumJoints> Dinv;
  std::array<Eigen::Vector3d, kNumJoints> dx;
  double f = cost(P, X);
  for (int it = 0; it < P.max_iterations; ++it) {
    for (int j = 0; j < kNumJoints; ++j) {
      if (!P.active[j]) continue;
      D[j] = P.info[j];
      b[j] = P.info_mean[j] - P.info[j] * X[j];
      O[j].setZero();
    }
    for (int j = 0; j < kNumJoints; ++j) {
      const int p = T.parent[j];
      if (!P.active[j] || p < 0 || !P.active[p]) continue;
      const Eigen::Vector3d d = X[j] - X[p];
      const double n = std::max(d.norm(), 1e-9);
      const double r = (n - P.length[j]) / P.sigma[j];
      const double w = 1.0 / (1.0 + r * r / c2);       // IRLS weight of the Cauchy loss
      const Eigen::Vector3d g = d / (n * P.sigma[j]);  // ∂r/∂X_j (= −∂r/∂X_p)
      const Eigen::Matrix3d H = w * g * g.transpose();
      D[j] += H;
      D[p] += H;
      O[j] = -H;
      b[j] -= w * r * g;
      b[p] += w * r * g;
    }
    // Block elimination, leaves first.
    for (int j : T.order) {
      if (!P.active[j]) continue;
      Dinv[j] = D[j].inverse();
      const int p = T.parent[j];
      if (p < 0 || !P.active[p]) continue;
      const Eigen::Matrix3d OD = O[j].transpose() * Dinv[j];  // block (p, j) · D_j⁻¹
      D[p] -= OD * O[j];
      b[p] -= OD * b[j];
    }
    for (auto it2 = T.order.rbegin(); it2 != T.order.rend(); ++it2) {
      const int j = *it2;
      if (!P.active[j]) continue;
      const int p = T.parent[j];
      Eigen::Vector3d rhs = b[j];
      if (p >= 0 && P.active[p]) rhs -= O[j] * dx[p];
      dx[j] = Dinv[j] * rhs;
    }
    // Step with backtracking: IRLS on a robust loss can overshoot.
    double step = 1.0, f_new = f, max_dx = 0;
    std::array<Eigen::Vector3d, kNumJoints> Xn = X;
    for (int ls = 0; ls < 6; ++ls, step *= 0.5) {
      max_dx = 0;
      for (int j = 0; j < kNumJoints; ++j)
        if (P.active[j]) {
          Xn[j] = X[j] + step * dx[j];
          max_dx = std::max(max_dx, step * dx[j].norm());
        }
      f_new = cost(P, Xn);
      if (f_new <= f + 1e-12) break;
    }
    if (!(f_new <= f + 1e-12)) return it > 0;
    X = Xn;
    f = f_new;
    if (max_dx < P.tolerance) break;
  }
  return true;
}

}  // namespace edgescene::pose3d
