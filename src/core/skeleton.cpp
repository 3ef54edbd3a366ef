#include "core/skeleton.hpp"

#include <limits>

namespace edgescene {

namespace {
constexpr std::array<const char*, kNumJoints> kNames = {
    "nose",    "l_eye", "r_eye", "l_ear",  "r_ear",  "l_shoulder", "r_shoulder", "l_elbow", "r_elbow", "l_wrist",
    "r_wrist", "l_hip", "r_hip", "l_knee", "r_knee", "l_ankle",    "r_ankle",    "neck",    "mid_hip"};
constexpr std::array<int, kNumJoints> kMirror = {0, 2, 1, 4, 3, 6, 5, 8, 7, 10, 9, 12, 11, 14, 13, 16, 15, 17, 18};

// docs/reference/original-system.md §4.2 (RangeFactor table, absolute mode).
constexpr std::array<Bone, kNumBones> kBones = {{
    {kMidHip, kRHip, 0.134, 0.033},
    {kMidHip, kLHip, 0.134, 0.033},
    {kRHip, kRKnee, 0.449, 0.051},
    {kLHip, kLKnee, 0.449, 0.051},
    {kRKnee, kRAnkle, 0.446, 0.051},
    {kLKnee, kLAnkle, 0.446, 0.051},
    {kNeck, kNose, 0.20, 0.025},
    {kNeck, kRShoulder, 0.15, 0.042},
    {kNeck, kLShoulder, 0.15, 0.042},
    {kRShoulder, kRElbow, 0.28, 0.045},
    {kLShoulder, kLElbow, 0.28, 0.045},
    {kRElbow, kRWrist, 0.25, 0.063},
    {kLElbow, kLWrist, 0.25, 0.063},
    {kMidHip, kNeck, 0.50, 0.071},
    {kNose, kREye, 0.05, 0.035},
    {kNose, kLEye, 0.05, 0.035},
    {kREye, kREar, 0.10, 0.05},
    {kLEye, kLEar, 0.10, 0.05},
}};

// BODY_25: 0 nose, 1 neck, 2 RSho, 3 RElb, 4 RWri, 5 LSho, 6 LElb, 7 LWri, 8 MidHip, 9 RHip, 10 RKnee,
// 11 RAnk, 12 LHip, 13 LKnee, 14 LAnk, 15 REye, 16 LEye, 17 REar, 18 LEar, 19..24 feet.
constexpr std::array<int, 25> kBody25 = {
    kNose,  kNeck,   kRShoulder, kRElbow, kRWrist, kLShoulder, kLElbow, kLWrist, kMidHip, kRHip, kRKnee, kRAnkle, kLHip,
    kLKnee, kLAnkle, kREye,      kLEye,   kREar,   kLEar,      -1,      -1,      -1,      -1,    -1,     -1};
// BODY_25B: COCO-17 order, then 17 UpperNeck, 18 HeadTop, 19..24 feet. UpperNeck sits above the
// shoulder line, so it is not our Neck (shoulder midpoint): not kept.
constexpr std::array<int, 25> kBody25b = {0,  1,  2,  3,  4,  5,  6,  7,  8,  9,  10, 11, 12,
                                          13, 14, 15, 16, -1, -1, -1, -1, -1, -1, -1, -1};
constexpr std::array<int, 12> kShelf = {kRAnkle, kRKnee,  kRHip,      kLHip,      kLKnee,  kLAnkle,
                                        kRWrist, kRElbow, kRShoulder, kLShoulder, kLElbow, kLWrist};
}  // namespace

const char* joint_name(int joint) {
  return joint >= 0 && joint < kNumJoints ? kNames[static_cast<std::size_t>(joint)] : "?";
}
int mirror_joint(int joint) { return kMirror[static_cast<std::size_t>(joint)]; }
std::span<const Bone> bone_priors() { return kBones; }

double estimated_stature(std::span<const double> L) {
  if (L.size() < kBones.size()) return std::numeric_limits<double>::quiet_NaN();
  // Bones 2/3 thighs, 4/5 shanks, 13 trunk, 6 neck–nose (kBones order).
  const double sum = 0.5 * (L[2] + L[3]) + 0.5 * (L[4] + L[5]) + L[13] + L[6];
  const double prior = kBones[2].length + kBones[4].length + kBones[13].length + kBones[6].length;
  constexpr double kPriorStature = 1.80;  // m: the priors' adult (their limbs are an adult male's)
  return sum * kPriorStature / prior;
}
const std::array<int, 25>& body25_to_joint() { return kBody25; }
const std::array<int, 25>& body25b_to_joint() { return kBody25b; }
const std::array<int, 12>& shelf14_body_from_joint() { return kShelf; }

JointClass joint_class(int j) {
  switch (j) {
    case kNose:
    case kLEye:
    case kREye:
    case kLEar:
    case kREar:
      return JointClass::kHead;
    case kLShoulder:
    case kRShoulder:
      return JointClass::kShoulders;
    case kLElbow:
    case kRElbow:
      return JointClass::kElbows;
    case kLWrist:
    case kRWrist:
      return JointClass::kWrists;
    case kLHip:
    case kRHip:
      return JointClass::kHips;
    case kLKnee:
    case kRKnee:
      return JointClass::kKnees;
    case kLAnkle:
    case kRAnkle:
      return JointClass::kAnkles;
    default:
      return JointClass::kOther;
  }
}

const char* joint_class_name(JointClass c) {
  switch (c) {
    case JointClass::kHead:
      return "head";
    case JointClass::kShoulders:
      return "shoulders";
    case JointClass::kElbows:
      return "elbows";
    case JointClass::kWrists:
      return "wrists";
    case JointClass::kHips:
      return "hips";
    case JointClass::kKnees:
      return "knees";
    case JointClass::kAnkles:
      return "ankles";
    default:
      return "other";
  }
}

}  // namespace edgescene
