#pragma once
// Reader for the 4DA skeleton text files: the Shelf ground truth `gt.txt` (15 joints) and 4DA's own
// output `skel.txt` (SKEL19). Layout (shelf-dev README): header `J F`, then per frame a person
// count and per person `id` plus a 4 × J matrix written row by row (x, y, z, confidence/active).
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "eval/metrics/shelf_joints.hpp"

namespace edgescene::eval {

struct SkeletonBody {
  int id = -1;
  Eigen::Matrix3Xd joints;  ///< 3 × J, metres, Shelf world frame (z up)
  Eigen::VectorXd conf;     ///< J; GT: always 1; SKEL19: 1 = active, 0 = inactive
  bool active(int j) const { return conf[j] > 0; }
  std::vector<bool> active_flags() const;
};

struct SkeletonFrame {
  std::vector<SkeletonBody> bodies;
  const SkeletonBody* find(int id) const;
};

struct SkeletonSequence {
  int joint_count = 0;
  std::vector<SkeletonFrame> frames;
};

/// Parses one stream (whitespace-insensitive). Throws std::runtime_error naming `name` and the
/// frame on truncation, garbage, a person count or id out of range, or trailing tokens.
SkeletonSequence parse_skeleton_text(std::istream& in, const std::string& name);
SkeletonSequence read_skeleton_text(const std::filesystem::path& file);

constexpr int kShelfGtJoints = 15;  ///< Shelf-14 + pelvis
/// Shelf-15 = Shelf-14 + pelvis (= hip midpoint).
struct Shelf15 {
  Eigen::Matrix<double, 3, kShelfGtJoints> joints = Eigen::Matrix<double, 3, kShelfGtJoints>::Zero();
  std::array<bool, kShelfGtJoints> valid{};
};

/// SKEL19 → Shelf-15 as 4DA's evaluation does: SKEL19 joint skel19_for_shelf15()[i] for each Shelf
/// joint i, then bottom/top head by the 4DA head rule. Inactive joints are invalid.
Shelf15 skel19_to_shelf15(const SkeletonBody& body);

/// A GT body (15 or 14 joints in Shelf order) → a complete ShelfPose with the GT id.
ShelfPose gt_to_shelf14(const SkeletonBody& body);

/// Every body of every frame: GT (J = 14/15) as is, SKEL19 (J = 19) via skel19_to_shelf14 with
/// `head_rule`. Throws for other joint counts.
std::vector<std::vector<ShelfPose>> to_shelf14_frames(const SkeletonSequence& seq,
                                                      HeadRule head_rule = HeadRule::kFourDA);

}  // namespace edgescene::eval
