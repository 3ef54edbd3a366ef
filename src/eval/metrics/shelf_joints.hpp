#pragma once
// The Shelf-14 joint set and the conversions into it, including the two synthetic head joints.
//
// Shelf-14 order: 0 R-ankle, 1 R-knee, 2 R-hip, 3 L-hip, 4 L-knee, 5 L-ankle, 6 R-wrist, 7 R-elbow,
// 8 R-shoulder, 9 L-shoulder, 10 L-elbow, 11 L-wrist, 12 bottom-head, 13 top-head.
// Neither COCO nor BODY_25 has the two head joints, so every method synthesises them; the rule
// changes the head score, so report it next to any number (docs/evaluation.md).
#include <Eigen/Core>
#include <array>
#include <vector>

#include "core/person.hpp"

namespace edgescene::eval {

constexpr int kShelfJoints = 14;
constexpr int kShelfBottomHead = 12;
constexpr int kShelfTopHead = 13;
using Shelf14 = Eigen::Matrix<double, 3, kShelfJoints>;

/// A pose in Shelf-14 order (metres) with per-joint validity; id = GT actor id or track id.
struct ShelfPose {
  int id = -1;
  Shelf14 joints = Shelf14::Zero();
  std::array<bool, kShelfJoints> valid{};
  int num_valid() const;
  /// All joints valid.
  static ShelfPose complete(const Shelf14& joints, int id = -1);
};

enum class HeadRule {
  /// 4D Association (Zhang et al. 2020): bottom-head = midpoint of the shoulder centre and the ear
  /// centre; top-head = bottom-head + 0.125 m along the face normal + 0.145 m along world z.
  kFourDA,
  /// VoxelPose (Tu et al. 2020), from shoulder centre S, nose N and ear centre E:
  /// bottom = 0.75·(S + 0.5·(N − S)) + 0.25·(S + E)/2,
  /// top = 0.75·(S + (N − S)∘(0.75, 0.75, 1.5)) + 0.25·(1.5·E − 0.5·S).
  kVoxelPose,
};
const char* head_rule_name(HeadRule rule);

/// 4DA's top-head offsets (metres), from its Shelf evaluation.
constexpr double kFourDAFaceOffset = 0.125;
constexpr double kFourDAUpOffset = 0.145;

/// 4DA head joints. face normal = normalised (neck − pelvis) × (R-shoulder − L-shoulder), which
/// points forward for an upright person (z up).
struct HeadJoints {
  Eigen::Vector3d bottom, top;
};
HeadJoints fourda_head(const Eigen::Vector3d& r_shoulder, const Eigen::Vector3d& l_shoulder,
                       const Eigen::Vector3d& ear_centre, const Eigen::Vector3d& neck, const Eigen::Vector3d& pelvis);
/// VoxelPose head joints (world z up: the 1.5 factor acts on z).
HeadJoints voxelpose_head(const Eigen::Vector3d& shoulder_centre, const Eigen::Vector3d& nose,
                          const Eigen::Vector3d& ear_centre);

/// Person3D (our Joint enum) → Shelf-14. Body joints 0..11 via shelf14_body_from_joint(); a missing
/// source joint leaves its slot invalid. Head joints per `rule`:
///  - both rules need both shoulders; the "ear centre" is the mean of the valid ears, else of the
///    valid eyes, else the nose (a fallback of ours: 4DA's SKEL19 always has both ears);
///  - kFourDA: neck = kNeck, else the shoulder midpoint; pelvis = kMidHip, else the hip midpoint.
///    Without a pelvis the face normal is unknown and only the bottom-head is set;
///  - kVoxelPose: needs the nose; ear centre fallback as above, with the nose itself as last resort.
ShelfPose to_shelf14(const Person3D& person, HeadRule rule = HeadRule::kFourDA);

/// 4DA SKEL19 order (shelf-dev README): 0 pelvis, 1 neck, 2 R-hip, 3 L-hip, 4 nose, 5 R-shoulder,
/// 6 L-shoulder, 7 R-knee, 8 L-knee, 9 R-ear, 10 L-ear, 11 R-elbow, 12 L-elbow, 13 R-ankle,
/// 14 L-ankle, 15 R-wrist, 16 L-wrist, 17 L-big-toe, 18 R-big-toe.
constexpr int kSkel19Joints = 19;
/// SKEL19 joint for Shelf joints 0..11 and (12, 13) = (neck, nose) before the head rule, then 14 = pelvis.
const std::array<int, 15>& skel19_for_shelf15();

/// SKEL19 (3 × 19, metres) → Shelf-14 as 4DA's evaluation does it: the joint map above, then both
/// head joints by `rule` (4DA's own evaluation: kFourDA; ear centre = mean of the active ears,
/// fallbacks as in to_shelf14). kVoxelPose scores 4DA's output with the rule used for ours, so that
/// a side-by-side under that rule compares like with like.
/// `active` (size 19, or empty = all active) marks usable joints; inactive ones stay invalid.
ShelfPose skel19_to_shelf14(const Eigen::Matrix3Xd& skel19, const std::vector<bool>& active = {},
                            HeadRule rule = HeadRule::kFourDA);

}  // namespace edgescene::eval
