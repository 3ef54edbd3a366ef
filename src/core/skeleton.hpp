#pragma once
// Joint sets and the human skeleton model.
//
// Sensors produce COCO-17 keypoints. The backend works on COCO-17 plus two derived joints, Neck and
// MidHip: 2D detectors that provide them (OpenPose BODY_25) fill them in, otherwise they are the
// midpoints of the shoulders and hips.
#include <array>
#include <span>

namespace edgescene {

enum Joint : int {
  kNose = 0,
  kLEye,
  kREye,
  kLEar,
  kREar,
  kLShoulder,
  kRShoulder,
  kLElbow,
  kRElbow,
  kLWrist,
  kRWrist,
  kLHip,
  kRHip,
  kLKnee,
  kRKnee,
  kLAnkle,
  kRAnkle,
  kNeck,
  kMidHip,
};
constexpr int kNumCocoJoints = 17;
constexpr int kNumJoints = 19;

const char* joint_name(int joint);
/// Mirror joint (left ↔ right); centre joints map to themselves.
int mirror_joint(int joint);

/// A bone with its length prior (metres): the skeleton model's range factors.
struct Bone {
  int a, b;
  double length, sigma;
};
constexpr int kNumBones = 18;
/// Bone-length priors of the authors' skeleton model (docs/reference/original-system.md §4.2, absolute mode):
/// kNumBones.
std::span<const Bone> bone_priors();
/// Standing height (m) estimated from bone lengths in bone_priors() order: shank + thigh + trunk
/// (MidHip–Neck) + Neck–Nose, times the prior skeleton's ratio of its 1.80 m stature to that sum (the
/// ankle's height and the head above the nose scale with the body). NaN when one of them is NaN.
double estimated_stature(std::span<const double> bone_lengths);

/// OpenPose BODY_25 index → Joint (or -1 for feet joints we do not keep).
const std::array<int, 25>& body25_to_joint();
/// OpenPose BODY_25B index → Joint (or -1). Its first 17 entries are COCO-17; 17 is UpperNeck.
const std::array<int, 25>& body25b_to_joint();
/// Shelf-14 joints 0..11 (ankles to wrists) → Joint. The two head joints need a head rule (eval).
const std::array<int, 12>& shelf14_body_from_joint();

/// Coarse joint class used by per-class error reports (paper Table 1).
enum class JointClass { kHead, kShoulders, kElbows, kWrists, kHips, kKnees, kAnkles, kOther };
JointClass joint_class(int joint);
const char* joint_class_name(JointClass c);

}  // namespace edgescene
