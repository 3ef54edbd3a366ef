#pragma once
// Per-person body model (ours; the original's skeleton model uses absolute adult bone priors,
// which give a 1.2 m child an adult's 45 cm thigh and shank): each track estimates its own bone
// lengths online. A new track starts from the priors scaled to the person's size (the median ratio
// of its well-triangulated bones to the priors); each later frame in which both joints of a bone are
// well triangulated (enough views, low reprojection error, not carried) adds a sample. The estimate
// is a robust running mean weighted by each sample's precision: the first sample sets it, each further
// one moves it by a Huber-clipped innovation with gain w / Σw (≈ 1/n for equal weights, n capped at
// memory_samples) — so it converges within about a second of good frames and then changes slowly, and
// one outlier view (a wrong joint in one frame) moves it by at most
// max_weight_ratio·clip_sigmas·spread/n. The skeleton model's bone factors take the estimate with its
// uncertainty.
#include <array>

#include "core/person.hpp"
#include "core/skeleton.hpp"

namespace edgescene::pose3d {

struct BodyModelOptions {
  /// The skeleton model's bone factors use the original's absolute adult priors (ablation), not the
  /// track's own lengths.
  bool absolute_bone_priors = false;
  int min_views = 3;               ///< both joints triangulated from ≥ 3 views (2 views have no redundancy)
  double max_reprojection = 0.01;  ///< normalised units (≈ 17 px at f = 1680): Pose2Sim's 15 px view gate, rounded
  int memory_samples = 300;        ///< gain floor 1/300: ≈ 10 s at 30 Hz to follow a slow drift
  double clip_sigmas = 2.5;        ///< Huber clip of a sample's innovation, in spreads
  /// Each sample weighted by 1 / the variance of its length (the two joints' triangulation covariances
  /// along the bone): a bone whose joints few or distant views fix, or the limb check inflated, comes
  /// out long on average — its noise across the bone only adds length (ours; docs/pose.md "Body model").
  bool precision_weighted = true;
  double max_weight_ratio = 4;  ///< a sample weighs at most 4 × the mean so far (ours: bounds one outlier's pull)
  double min_spread = 0.01;     ///< m: floor of a bone's per-frame spread (keypoint centres jitter ≳ 1 cm)
  /// m: σ of the bone factor once the length is known: the joint centres a 2D detector marks move
  /// with the limb's pose relative to the bones' true ends (our choice; docs/pose.md "Body model").
  double model_sigma = 0.02;
  /// m: left and right lengths are pulled together as if measured with this much true asymmetry
  /// (0 = no symmetry constraint).
  double symmetry_sigma = 0.01;
};

struct BoneLength {
  double length = 0;  ///< m
  double sigma = 1;   ///< m: σ of the bone factor
};
using BoneLengths = std::array<BoneLength, kNumBones>;

/// The original's absolute priors (bone_priors()) as BoneLengths.
BoneLengths absolute_bone_lengths();

/// The person's size relative to the priors: the median of length / prior over its well-triangulated
/// limb and trunk bones; 1 when none qualifies.
double body_scale(const Person3D& measured, const BodyModelOptions& options = {});

class BodyModel {
 public:
  /// Priors scaled by body_scale(measured); no samples yet.
  void initialise(const Person3D& measured, const BodyModelOptions& options = {});
  /// Adds this frame's samples (measured = the triangulated person before the skeleton model).
  void update(const Person3D& measured, const BodyModelOptions& options = {});
  /// The bone factors' lengths and σ (symmetry applied).
  BoneLengths lengths(const BodyModelOptions& options = {}) const;
  double scale() const { return scale_; }
  int samples(int bone) const { return count_[bone]; }
  /// Standing height from the current lengths (estimated_stature).
  double stature() const;

 private:
  double scale_ = 1;
  std::array<double, kNumBones> length_{}, spread_{}, weight_{};
  std::array<int, kNumBones> count_{};
};

}  // namespace edgescene::pose3d
