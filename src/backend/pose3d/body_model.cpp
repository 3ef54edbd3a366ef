#include "backend/pose3d/body_model.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace edgescene::pose3d {

namespace {

bool well_triangulated(const Joint3D& j, const BodyModelOptions& o) {
  return j.valid() && !j.carried && j.views >= o.min_views && j.reprojection <= o.max_reprojection;
}

// A bone's length this frame, or < 0 when either joint is not well triangulated.
double sample(const Person3D& p, const Bone& b, const BodyModelOptions& o) {
  if (!well_triangulated(p.joints[b.a], o) || !well_triangulated(p.joints[b.b], o)) return -1;
  return (p.joints[b.a].pos - p.joints[b.b].pos).norm();
}

// The sample's weight: 1 / the variance of its length, the two joints' covariances along the bone
// (floored at min_spread²), or 1 without precision weighting; 0 (no sample) when it is not finite.
double sample_weight(const Person3D& p, const Bone& b, const BodyModelOptions& o) {
  if (!o.precision_weighted) return 1.0;
  const Eigen::Vector3d d = p.joints[b.a].pos - p.joints[b.b].pos;
  const Eigen::Vector3d u = d.normalized();
  const double var = u.dot((p.joints[b.a].cov + p.joints[b.b].cov) * u);
  return std::isfinite(var) ? 1.0 / std::max(var, o.min_spread * o.min_spread) : 0.0;
}

// Limb and trunk bones: the face bones (≤ 10 cm, σ up to 5 cm) say little about a body's size.
bool sizes_body(const Bone& b) { return b.length >= 0.13; }

}  // namespace

BoneLengths absolute_bone_lengths() {
  BoneLengths L;
  const auto priors = bone_priors();
  for (int b = 0; b < kNumBones; ++b) L[b] = {priors[b].length, priors[b].sigma};
  return L;
}

double body_scale(const Person3D& p, const BodyModelOptions& o) {
  std::vector<double> ratios;
  for (const Bone& b : bone_priors()) {
    if (!sizes_body(b)) continue;
    const double d = sample(p, b, o);
    if (d > 0) ratios.push_back(d / b.length);
  }
  if (ratios.empty()) return 1.0;
  std::nth_element(ratios.begin(), ratios.begin() + static_cast<long>(ratios.size() / 2), ratios.end());
  // Clamped to a toddler's and a very tall adult's size: a wrong first frame must not start absurd.
  return std::clamp(ratios[ratios.size() / 2], 0.45, 1.25);
}

void BodyModel::initialise(const Person3D& measured, const BodyModelOptions& o) {
  scale_ = body_scale(measured, o);
  const auto priors = bone_priors();
  for (int b = 0; b < kNumBones; ++b) {
    length_[b] = scale_ * priors[b].length;
    spread_[b] = scale_ * priors[b].sigma;
    count_[b] = 0;
    weight_[b] = 0;
  }
}

void BodyModel::update(const Person3D& measured, const BodyModelOptions& o) {
  const auto priors = bone_priors();
  for (int b = 0; b < kNumBones; ++b) {
    const double d = sample(measured, priors[b], o);
    double w = d > 0 ? sample_weight(measured, priors[b], o) : 0.0;
    if (w <= 0) continue;
    const int n = std::min(++count_[b], o.memory_samples);
    if (n == 1) {
      length_[b] = d;
      weight_[b] = w;
      continue;
    }
    // At most max_weight_ratio × the mean weight so far: one sample moves the length by at most
    // that many times a plain sample's share, however precise its joints look.
    const double forget = 1.0 - 1.0 / o.memory_samples;
    const double older =
        o.memory_samples * (1.0 - std::pow(forget, count_[b] - 1));  // Σ forget^k over the earlier samples
    w = std::min(w, o.max_weight_ratio * weight_[b] / older);
    // Σ of the weights, each older one forgotten by 1/memory_samples: with equal weights the gain is
    // ≈ 1/n, then ≈ 1/memory_samples.
    weight_[b] = weight_[b] * forget + w;
    const double s = std::max(spread_[b], o.min_spread);
    const double r = std::clamp(d - length_[b], -o.clip_sigmas * s, o.clip_sigmas * s);
    length_[b] += r * w / weight_[b];
    // Mean absolute innovation × √(π/2): σ under Gaussian noise; its clipped form is robust.
    spread_[b] += (std::abs(r) * 1.2533 - spread_[b]) / std::min(n, 30);
  }
}

BoneLengths BodyModel::lengths(const BodyModelOptions& o) const {
  if (o.absolute_bone_priors) return absolute_bone_lengths();
  BoneLengths L;
  const auto priors = bone_priors();
  std::array<double, kNumBones> var{};
  for (int b = 0; b < kNumBones; ++b) {
    // Before its first sample a bone has the scaled prior's σ; then the standard error of its mean
    // plus the model's σ.
    const double se2 = count_[b] ? spread_[b] * spread_[b] / std::min(count_[b], o.memory_samples) : 0;
    var[b] = count_[b] ? se2 + o.model_sigma * o.model_sigma : std::pow(scale_ * priors[b].sigma, 2);
    L[b] = {length_[b], std::sqrt(var[b])};
  }
  if (o.symmetry_sigma <= 0) return L;
  const auto is_mirror = [&](int a, int b) {
    return priors[a].a == mirror_joint(priors[b].a) && priors[a].b == mirror_joint(priors[b].b) && a != b;
  };
  const BoneLengths own = L;
  for (int a = 0; a < kNumBones; ++a)
    for (int b = 0; b < kNumBones; ++b) {
      if (!is_mirror(a, b)) continue;
      // The mirror bone as a second measurement of this one, σ² grown by the true asymmetry.
      const double wa = 1 / var[a], wb = 1 / (var[b] + o.symmetry_sigma * o.symmetry_sigma);
      L[a].length = (wa * own[a].length + wb * own[b].length) / (wa + wb);
    }
  return L;
}

double BodyModel::stature() const {
  std::array<double, kNumBones> l{};
  for (int b = 0; b < kNumBones; ++b) l[b] = length_[b];
  return estimated_stature(l);
}

}  // namespace edgescene::pose3d
