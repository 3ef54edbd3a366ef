#include "backend/pose3d/skeleton_model.hpp"
#include "backend/pose3d/skeleton_tree_solver.hpp"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <cmath>

namespace edgescene::pose3d {

namespace {

// r = U (X − m), with UᵀU = Σ⁻¹: a whitened position measurement.
class PositionFactor : public ceres::SizedCostFunction<3, 3> {
 public:
  PositionFactor(const Eigen::Vector3d& m, const Eigen::Matrix3d& cov) : m_(m) {
    Eigen::LLT<Eigen::Matrix3d> llt(cov.inverse());
    U_ = llt.matrixU();
  }
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    Eigen::Map<const Eigen::Vector3d> X(p[0]);
    Eigen::Map<Eigen::Vector3d> res(r);
    res = U_ * (X - m_);
    if (J && J[0]) {
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> jac(J[0]);
      jac = U_;
    }
    return true;
  }

 private:
  Eigen::Vector3d m_;
  Eigen::Matrix3d U_;
};

// r = (‖a − b‖ − L) / σ.
class BoneFactor : public ceres::SizedCostFunction<1, 3, 3> {
 public:
  BoneFactor(double length, double sigma) : L_(length), s_(sigma) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    const Eigen::Vector3d d = Eigen::Map<const Eigen::Vector3d>(p[0]) - Eigen::Map<const Eigen::Vector3d>(p[1]);
    const double n = std::max(d.norm(), 1e-9);
    r[0] = (n - L_) / s_;
    if (J) {
      const Eigen::Vector3d g = d / (n * s_);
      if (J[0]) Eigen::Map<Eigen::Vector3d>{J[0]} = g;
      if (J[1]) Eigen::Map<Eigen::Vector3d>{J[1]} = -g;
    }
    return true;
  }

 private:
  double L_, s_;
};

bool usable_cov(const Eigen::Matrix3d& c) {
  return c.allFinite() && c.diagonal().minCoeff() > 0 && c.determinant() > 0;
}

}  // namespace

namespace {

// r = (z − z0) / σ: the ground-contact factor of an ankle.
class HeightFactor : public ceres::SizedCostFunction<1, 3> {
 public:
  HeightFactor(double z0, double sigma) : z0_(z0), s_(sigma) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    r[0] = (p[0][2] - z0_) / s_;
    if (J && J[0]) J[0][0] = 0, J[0][1] = 0, J[0][2] = 1 / s_;
    return true;
  }

 private:
  double z0_, s_;
};

// The unary factors of one joint: (mean, covariance) pairs, and an optional height factor.
struct JointFactors {
  int count = 0;
  bool height = false;
  double height_z = 0, height_sigma = 1;
  std::array<Eigen::Vector3d, 2> mean;
  std::array<Eigen::Matrix3d, 2> cov;
  void add(const Eigen::Vector3d& m, const Eigen::Matrix3d& c) {
    mean[count] = m;
    cov[count] = c;
    ++count;
  }
};

bool solve_ceres(const std::array<JointFactors, kNumJoints>& F, const std::array<bool, kNumJoints>& active,
                 const BoneLengths& L, const SkeletonModelOptions& o, std::array<Eigen::Vector3d, kNumJoints>& X) {
  ceres::Problem problem;
  for (int j = 0; j < kNumJoints; ++j)
    for (int k = 0; k < F[j].count; ++k)
      problem.AddResidualBlock(new PositionFactor(F[j].mean[k], F[j].cov[k]), nullptr, X[j].data());
  for (int j = 0; j < kNumJoints; ++j)
    if (F[j].height) problem.AddResidualBlock(new HeightFactor(F[j].height_z, F[j].height_sigma), nullptr, X[j].data());
  const auto bones = bone_priors();
  for (int i = 0; i < kNumBones; ++i)
    if (active[bones[i].a] && active[bones[i].b])
      problem.AddResidualBlock(new BoneFactor(L[i].length, L[i].sigma), new ceres::CauchyLoss(o.bone_loss_scale),
                               X[bones[i].a].data(), X[bones[i].b].data());
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  so.max_num_iterations = o.max_iterations;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.function_tolerance = 1e-8;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  return summary.IsSolutionUsable();
}

bool solve_tree_gn(const std::array<JointFactors, kNumJoints>& F, const std::array<bool, kNumJoints>& active,
                   const BoneLengths& L, const SkeletonModelOptions& o, std::array<Eigen::Vector3d, kNumJoints>& X) {
  TreeProblem P;
  for (int j = 0; j < kNumJoints; ++j)
    if (const int b = tree_bone(j); b >= 0) P.length[j] = L[b].length, P.sigma[j] = L[b].sigma;
  P.active = active;
  P.cauchy_scale = o.bone_loss_scale;
  P.max_iterations = o.max_iterations;
  for (int j = 0; j < kNumJoints; ++j) {
    P.info[j].setZero();
    P.info_mean[j].setZero();
    for (int k = 0; k < F[j].count; ++k) {
      const Eigen::Matrix3d L = F[j].cov[k].inverse();
      P.info[j] += L;
      P.info_mean[j] += L * F[j].mean[k];
    }
    if (F[j].height) {
      const double w = 1.0 / (F[j].height_sigma * F[j].height_sigma);
      P.info[j](2, 2) += w;
      P.info_mean[j](2) += w * F[j].height_z;
    }
  }
  return solve_tree(P, X);
}

}  // namespace

bool refine_skeleton(Person3D& person, const SkeletonPrior* prior, const SkeletonModelOptions& o) {
  if (!o.enabled) return true;
  std::array<Eigen::Vector3d, kNumJoints> X;
  std::array<bool, kNumJoints> active{}, carried{};
  std::array<JointFactors, kNumJoints> F;
  const Eigen::Matrix3d temporal_cov = Eigen::Matrix3d::Identity() * o.temporal_sigma * o.temporal_sigma;
  const Eigen::Matrix3d carry_cov = Eigen::Matrix3d::Identity() * o.carry_sigma * o.carry_sigma;
  for (int j = 0; j < kNumJoints; ++j) {
    const Joint3D& m = person.joints[j];
    const bool recent = prior && prior->predicted.joints[j].valid() && prior->age[j] <= o.carry_max_age;
    if (m.valid() && usable_cov(m.cov)) {
      X[j] = m.pos;
      active[j] = true;
      F[j].add(m.pos, m.cov);
      if (o.temporal && recent)
        F[j].add(prior->predicted.joints[j].pos,
                 prior->motion_covariance ? prior->predicted.joints[j].cov : temporal_cov);
    } else if (recent) {
      X[j] = prior->predicted.joints[j].pos;
      active[j] = carried[j] = true;
      F[j].add(X[j], carry_cov);
    }
  }
  if (o.ground_contact)
    for (int j : {kLAnkle, kRAnkle}) {
      const double z0 = o.floor_z + o.ankle_height;
      if (!active[j] || X[j].z() < z0 - o.floor_gate_below || X[j].z() > z0 + o.floor_gate_above) continue;
      F[j].height = true;
      F[j].height_z = z0;
      F[j].height_sigma = o.ankle_height_sigma;
    }
  static const BoneLengths kAbsolute = absolute_bone_lengths();
  const BoneLengths& L = prior && prior->bones ? *prior->bones : kAbsolute;
  const bool ok =
      o.solver == SkeletonSolver::kCeres ? solve_ceres(F, active, L, o, X) : solve_tree_gn(F, active, L, o, X);
  if (!ok) return false;
  for (int j = 0; j < kNumJoints; ++j) {
    if (!active[j] || !X[j].allFinite()) continue;
    Joint3D& out = person.joints[j];
    out.pos = X[j];
    if (carried[j]) {
      out.conf = o.carried_conf;
      out.carried = true;
      out.cov = prior->predicted.joints[j].cov + carry_cov;
    }
  }
  return true;
}

}  // namespace edgescene::pose3d
