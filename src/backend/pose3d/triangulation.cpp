#include "backend/pose3d/triangulation.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>

#include "backend/pose3d/normal_equations.hpp"

namespace edgescene::pose3d {

namespace {

// The person's size relative to the bone priors: the median ratio of its bones to them (1 when fewer
// than three bones are seen), clamped to a child's and a tall adult's range.
double body_scale(const std::array<Joint3D, kNumJoints>& J) {
  std::array<double, kNumBones> r;  // on the stack: no allocation per person
  std::size_t n = 0;
  for (const Bone& b : bone_priors())
    if (J[b.a].valid() && J[b.b].valid() && b.length > 0) r[n++] = (J[b.a].pos - J[b.b].pos).norm() / b.length;
  if (n < 3) return 1.0;
  std::nth_element(r.begin(), r.begin() + static_cast<long>(n / 2), r.begin() + static_cast<long>(n));
  return std::clamp(r[n / 2], 0.5, 1.5);
}

// The Gauss–Newton system of Σ ρ((π(X) − x)ᵀ Σ⁻¹ (π(X) − x)) at X: without a robust scale (inv_c2 = 0)
// ρ(s) = s, least squares (the original). With one, c = 1 / √inv_c2, the Cauchy loss
// ρ(s) = c² log(1 + s / c²), linearised as iteratively reweighted least squares: a view's weight
// 1 / (1 + s / c²) falls with its squared Mahalanobis residual s under its own covariance, so a view
// whose joint collapsed onto an occluder or another person pulls the point far less, also when the
// leave-one-out pruning kept it (its threshold is the original's 21 px). The same pass gives the
// conf-weighted mean reprojection error at X (the pruning's criterion). JointSystem gives it and the
// DLT's normal equations below: over the views as arrays when they fit (normal_equations.hpp), else
// one view at a time; both give the same bits.
class JointSystem {
 public:
  explicit JointSystem(const ViewArrays& arrays) : arrays_(&arrays) {}  // at most kMaxViews views
  explicit JointSystem(const std::vector<JointObservation>& obs) : obs_(&obs) {}
  int size() const { return arrays_ ? arrays_->n : static_cast<int>(obs_->size()); }
  const Camera& camera(int i) const { return arrays_ ? *arrays_->camera[i] : *(*obs_)[i].camera; }
  Eigen::Vector2d xn(int i) const {
    return arrays_ ? Eigen::Vector2d(arrays_->xn[0][i], arrays_->xn[1][i]) : (*obs_)[i].xn;
  }
  double conf(int i) const { return arrays_ ? arrays_->conf[i] : (*obs_)[i].conf; }
  NormalEquations at(const char* use, const Eigen::Vector3d& X, double inv_c2) const {
    return arrays_ ? normal_equations(*arrays_, use, X, inv_c2) : normal_equations_reference(*obs_, use, X, inv_c2);
  }
  int dlt_system(const char* use, Eigen::Matrix3d* AtA, Eigen::Vector3d* Atb) const {
    return arrays_ ? dlt_normal_equations(*arrays_, use, AtA, Atb)
                   : dlt_normal_equations_reference(*obs_, use, AtA, Atb);
  }

 private:
  const ViewArrays* arrays_ = nullptr;
  const std::vector<JointObservation>* obs_ = nullptr;
};

// Confidence-weighted DLT: each view adds two unit-normalised rows x·P3 − P1, y·P3 − P2 (times conf).
// With the last coordinate fixed to 1 (inhomogeneous form, exact for finite points) the normal
// equations are 3×3: a fraction of the cost of the SVD / 4×4 eigen solve, and the Gauss–Newton
// refinement that follows removes the algebraic bias of either.
bool dlt(const JointSystem& system, const char* use, Eigen::Vector3d* X) {
  Eigen::Matrix3d AtA;
  Eigen::Vector3d Atb;
  const int n = system.dlt_system(use, &AtA, &Atb);
  if (n < 2) return false;
  if (std::abs(AtA.determinant()) < 1e-300) return false;
  *X = AtA.inverse() * Atb;  // closed-form 3×3 inverse: cheaper than a factorisation here
  return X->allFinite();
}

double reprojection_error(const JointSystem& system, const char* use, const Eigen::Vector3d& X) {
  double sum = 0, wsum = 0;
  for (int i = 0; i < system.size(); ++i) {
    if (!use[i]) continue;
    const Eigen::Vector3d Xc = system.camera(i).to_camera(X);
    const double e = Xc.z() > 1e-6 ? (Xc.head<2>() / Xc.z() - system.xn(i)).norm() : 1.0;
    sum += system.conf(i) * e;
    wsum += system.conf(i);
  }
  return wsum > 0 ? sum / wsum : 1e9;
}

// Gauss–Newton steps from X, starting from the system `ne` at X: o.refine_iterations of least squares,
// or o.robust_iterations reweighted ones with a robust scale. Returns the covariance H⁻¹ of the system
// at the last linearisation point (one step from the solution, which changes it negligibly and saves
// a pass over the views). Reweighted, H⁻¹ is conservative (by ≈ 1 / w on clean views): it is larger
// where views were discounted, which tells the skeleton model which joints to trust less. The
// M-estimator's sandwich H⁻¹ (Σ w² Jᵀ Σ⁻¹ J) H⁻¹ was tried and made every Table 1 row 0.4–1.2 mm worse.
Eigen::Matrix3d refine(const JointSystem& system, const char* use, Eigen::Vector3d* X, NormalEquations ne,
                       const TriangulationOptions& o) {
  const double inv_c2 = o.robust_scale > 0 ? 1.0 / (o.robust_scale * o.robust_scale) : 0.0;
  const int steps = inv_c2 > 0 ? o.robust_iterations : o.refine_iterations;
  for (int it = 0; it < steps; ++it) {
    if (it > 0) ne = system.at(use, *X, inv_c2);
    const Eigen::Vector3d dx = -(ne.H.inverse() * ne.g);
    // A step longer than 0.5 m means a degenerate geometry: keep the DLT point.
    if (!dx.allFinite() || dx.norm() > 0.5) break;
    *X += dx;
    if (dx.norm() < 1e-7) break;
  }
  return ne.H.inverse();
}

// triangulate_joint over the views of `system`.
JointEstimate triangulate(const JointSystem& system, const TriangulationOptions& o) {
  JointEstimate out;
  const int views = system.size();
  if (views < 2) return out;
  std::array<char, ViewArrays::kMaxViews> use_buffer;  // on the stack unless the rig is larger
  std::vector<char> use_large;
  char* use = use_buffer.data();
  if (views > static_cast<int>(use_buffer.size())) use_large.resize(views), use = use_large.data();
  std::fill(use, use + views, 1);
  Eigen::Vector3d X;
  if (!dlt(system, use, &X)) return out;
  const double inv_c2 = o.robust_scale > 0 ? 1.0 / (o.robust_scale * o.robust_scale) : 0.0;
  NormalEquations ne = system.at(use, X, inv_c2);  // the first step's system, and the error
  double err = ne.error();
  double max_err = o.max_reprojection;
  if (o.max_reprojection_px > 0) {
    double f = 0;
    for (int i = 0; i < views; ++i) f += 0.5 * (system.camera(i).K()(0, 0) + system.camera(i).K()(1, 1));
    max_err = std::min(max_err, o.max_reprojection_px * static_cast<double>(views) / f);
  }
  int n = views;
  // Leave-one-out pruning while the error is too large and ≥ 3 views remain. Only the views with the
  // largest residuals are tried (an outlier view is almost always among them): O(views) per step
  // instead of the original's O(views²), which made 31-camera rigs super-linear.
  std::vector<std::pair<double, int>> residuals;
  while (err > max_err && n >= 3) {
    residuals.clear();
    for (int i = 0; i < views; ++i) {
      if (!use[i]) continue;
      const Eigen::Vector3d Xc = system.camera(i).to_camera(X);
      const double e = Xc.z() > 1e-6 ? (Xc.head<2>() / Xc.z() - system.xn(i)).norm() : 1e9;
      residuals.emplace_back(e, i);
    }
    const std::size_t tries = std::min<std::size_t>(residuals.size(), o.loo_candidates);
    std::partial_sort(residuals.begin(), residuals.begin() + tries, residuals.end(), std::greater<>());
    int best = -1;
    double best_err = err;
    Eigen::Vector3d best_X = X;
    for (std::size_t k = 0; k < tries; ++k) {
      const int i = residuals[k].second;
      use[i] = 0;
      Eigen::Vector3d Xi;
      if (dlt(system, use, &Xi)) {
        const double e = reprojection_error(system, use, Xi);
        if (e < best_err) {
          best_err = e;
          best = i;
          best_X = Xi;
        }
      }
      use[i] = 1;
    }
    if (best < 0 || best_err >= o.loo_improvement * err) break;
    use[best] = 0;
    --n;
    X = best_X;
    err = best_err;
    ne = system.at(use, X, inv_c2);
  }
  // err stays the DLT point's error (the original's criterion): it decided the pruning above.
  Eigen::Matrix3d cov = refine(system, use, &X, ne, o);
  if (!cov.allFinite() || cov.diagonal().minCoeff() <= 0) cov = Eigen::Matrix3d::Identity() * 0.01;
  double conf = 0;
  for (int i = 0; i < views; ++i)
    if (use[i]) conf += system.conf(i);
  conf /= n;
  if (err > o.max_reprojection) conf *= o.max_reprojection / err;
  out.pos = X;
  out.cov = 0.5 * (cov + cov.transpose());
  out.conf = conf;
  out.reprojection = err;
  out.views = n;
  return out;
}

}  // namespace

JointEstimate triangulate_joint(const std::vector<JointObservation>& obs, const TriangulationOptions& o) {
  ViewArrays arrays;
  return arrays.assign(obs) ? triangulate(JointSystem(arrays), o) : triangulate(JointSystem(obs), o);
}

void inflate_limb_violations(Person3D& person, const TriangulationOptions& o, const BoneLengths* own) {
  auto& J = person.joints;
  const auto priors = bone_priors();
  // Each bone's expected length: the track's own, else the priors (scaled to this person's size when
  // limb_check_scaled). σ is the prior's, scaled alike, so the check's strength does not change.
  std::array<double, kNumBones> scale{};
  const double person_scale = o.limb_check_scaled ? body_scale(J) : 1.0;
  std::array<double, kNumBones> ratios;  // on the stack: no allocation per person
  std::size_t n = 0;
  for (int b = 0; b < kNumBones; ++b) {
    scale[b] = own ? (*own)[b].length / priors[b].length : person_scale;
    if (own && priors[b].length >= 0.13) ratios[n++] = scale[b];
  }
  double shoulder_scale = person_scale;
  if (own && n > 0) {
    std::nth_element(ratios.begin(), ratios.begin() + static_cast<long>(n / 2), ratios.begin() + static_cast<long>(n));
    shoulder_scale = ratios[n / 2];
  }
  for (int b = 0; b < kNumBones; ++b) {
    const Bone& bone = priors[b];
    if (!J[bone.a].valid() || !J[bone.b].valid()) continue;
    const double d = (J[bone.a].pos - J[bone.b].pos).norm();
    double dev = d - scale[b] * bone.length;
    if (own) dev = std::copysign(std::max(0.0, std::abs(dev) - o.limb_dead_zone * scale[b] * bone.sigma), dev);
    const double s = o.limb_penalty * dev / (scale[b] * bone.sigma);
    J[bone.b].cov.diagonal().array() += s * s;
  }
  if (J[kLShoulder].valid() && J[kRShoulder].valid()) {
    const double d = (J[kLShoulder].pos - J[kRShoulder].pos).norm();
    // No dead zone here: measured on the real videos (mocap), with one the adult lost 2 more frames.
    const double s =
        o.limb_penalty * (d - shoulder_scale * o.shoulder_width) / (shoulder_scale * o.shoulder_width_sigma);
    J[kLShoulder].cov.diagonal().array() += s * s;
    J[kRShoulder].cov.diagonal().array() += s * s;
  }
}

Person3D triangulate_person(const Hypothesis& hyp, const std::vector<PreparedView>& views, const Rig& rig,
                            const TriangulationOptions& o) {
  Person3D person;
  if (hyp.observations.size() < 2) return person;
  // Each joint's views straight into the arrays (no JointObservation vector) while they fit.
  const bool batched = hyp.observations.size() <= static_cast<std::size_t>(ViewArrays::kMaxViews);
  ViewArrays arrays;
  std::vector<JointObservation> obs;
  double score_sum = 0;
  for (int j = 0; j < kNumJoints; ++j) {
    arrays.clear();
    obs.clear();
    for (const auto& [v, p] : hyp.observations) {
      const PreparedJoint& pj = views[v].persons[p].joints[j];
      if (pj.conf <= 0) continue;
      const Camera& camera = rig.cameras[views[v].camera];
      if (batched)
        arrays.add(camera, pj.xn, pj.cov.inverse(), pj.conf);  // the inverse make_observation computes
      else
        obs.push_back(make_observation(&camera, pj.xn, pj.cov, pj.conf));
    }
    if (batched) arrays.finish();
    const JointSystem system = batched ? JointSystem(arrays) : JointSystem(obs);
    if (system.size() < 2) continue;
    const JointEstimate e = triangulate(system, o);
    if (e.conf <= 0) continue;
    person.joints[j].pos = e.pos;
    person.joints[j].cov = e.cov;
    person.joints[j].conf = e.conf;
    person.joints[j].views = e.views;
    person.joints[j].reprojection = e.reprojection;
  }
  // Root: MidHip, else the hips' midpoint.
  auto& J = person.joints;
  Eigen::Vector3d root;
  if (J[kMidHip].valid())
    root = J[kMidHip].pos;
  else if (J[kLHip].valid() && J[kRHip].valid())
    root = 0.5 * (J[kLHip].pos + J[kRHip].pos);
  else {
    int n = 0;
    root.setZero();
    for (const auto& j : J)
      if (j.valid()) root += j.pos, ++n;
    if (n == 0) return person;
    root /= n;
  }
  for (auto& j : J)
    if (j.valid() && (j.pos - root).norm() > o.max_root_distance) j.conf = 0;
  // Mean ankle height must be plausible for a person standing or sitting on the floor (z up).
  int na = 0;
  double az = 0;
  for (int a : {kLAnkle, kRAnkle})
    if (J[a].valid()) az += J[a].pos.z(), ++na;
  if (na && (az / na < o.ankle_z_min || az / na > o.ankle_z_max)) return person;
  if (o.limb_check) inflate_limb_violations(person, o);
  int valid = 0;
  for (const auto& j : J)
    if (j.valid()) ++valid, score_sum += j.conf;
  if (valid < o.min_valid_joints) return person;
  person.score = score_sum / valid;
  person.views = static_cast<int>(hyp.observations.size());
  return person;
}

std::vector<Person3D> triangulate_all(const std::vector<Hypothesis>& hyps, const std::vector<PreparedView>& views,
                                      const Rig& rig, const TriangulationOptions& o) {
  std::vector<Person3D> persons;
  for (const Hypothesis& h : hyps) {
    if (h.observations.size() < 2) continue;
    Person3D p = triangulate_person(h, views, rig, o);
    if (p.score > 0) persons.push_back(std::move(p));
  }
  // Merge duplicates (one person split into two hypotheses): score-weighted joints.
  std::sort(persons.begin(), persons.end(), [](const Person3D& a, const Person3D& b) { return a.score > b.score; });
  std::vector<Person3D> merged;
  for (Person3D& p : persons) {
    Person3D* target = nullptr;
    for (Person3D& m : merged)
      if (m.mean_distance(p) < o.merge_distance) {
        target = &m;
        break;
      }
    if (!target) {
      merged.push_back(std::move(p));
      continue;
    }
    for (int j = 0; j < kNumJoints; ++j) {
      Joint3D& a = target->joints[j];
      const Joint3D& b = p.joints[j];
      if (!b.valid()) continue;
      if (!a.valid()) {
        a = b;
        continue;
      }
      const double w = a.conf / (a.conf + b.conf);
      a.pos = w * a.pos + (1 - w) * b.pos;
      a.cov = 0.5 * (a.cov + b.cov);
      a.conf = std::max(a.conf, b.conf);
      a.views = std::max(a.views, b.views);
      a.reprojection = std::max(a.reprojection, b.reprojection);
    }
    target->score = std::max(target->score, p.score);
    target->views += p.views;
  }
  return merged;
}

}  // namespace edgescene::pose3d
