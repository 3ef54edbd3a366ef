#pragma once
// The standard Shelf PCP protocol (VoxelPose's `evaluate`, which MvP, Faster VoxelPose,
// PlaneSweepPose and mmpose copy; shelf-dev README "Standard Shelf PCP protocol"), plus MPJPE.
//
// Per frame and GT person: the prediction with the smallest mean per-joint distance over the 14
// Shelf joints is its match (no one-to-one constraint; false positives cost nothing). The 10 parts
// of the match are tested with α = 0.5; a frame without any prediction counts 10 wrong parts.
// Per-actor PCP = correct parts / (10 × frames in which the actor has GT); the average is over the
// actors of `average_actors` that have GT (papers: actors 1–3 = ids 0..2; actor 4 excluded).
#include <array>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "eval/metrics/shelf_joints.hpp"

namespace edgescene::eval {

enum class PartTest {
  kAverage,  ///< (‖p̂a − pa‖ + ‖p̂b − pb‖)/2 ≤ α·‖pa − pb‖: what all published Shelf numbers use
  kStrict,   ///< both ‖p̂a − pa‖ ≤ α·L and ‖p̂b − pb‖ ≤ α·L (about 4–5 points lower)
};

constexpr int kShelfParts = 10;
/// Part end points in Shelf-14 indices; the torso (part 9) runs from the hip midpoint ((2)+(3))/2,
/// written as index -1, to the bottom-head 12.
const std::array<std::pair<int, int>, kShelfParts>& shelf_parts();
const char* shelf_part_name(int part);

/// The bone groups of the published per-part tables.
struct PartGroup {
  const char* name;
  std::vector<int> parts;
};
const std::vector<PartGroup>& shelf_part_groups();

struct ShelfPcpOptions {
  double alpha = 0.5;                           ///< standard PCP threshold factor
  PartTest test = PartTest::kAverage;           ///< published numbers use the average form
  std::vector<int> average_actors = {0, 1, 2};  ///< GT ids of actors 1–3 (papers leave actor 4 out)
  /// MPJPE only counts matches whose mean joint error is below this (m); +inf = every match, as PCP.
  double mpjpe_max_error_m = std::numeric_limits<double>::infinity();
};

/// One frame of input: GT persons (id = GT actor id, complete) and predicted persons (any id).
struct PcpFrame {
  std::vector<ShelfPose> gt;
  std::vector<ShelfPose> pred;
};

/// One part of one matched frame under the test: the tested error (the mean end-point error for
/// the average test, the larger one for the strict test) against α × the GT part length; correct
/// when error ≤ limit. Both are NaN when there was no prediction to match or an end point was invalid.
struct PartScore {
  int frame = -1;  ///< index into the frames given to evaluate_shelf_pcp
  int part = -1;   ///< 0..kShelfParts-1 (shelf_part_name)
  double error_m = std::numeric_limits<double>::quiet_NaN();
  double limit_m = std::numeric_limits<double>::quiet_NaN();
};

struct ActorPcp {
  int id = -1;
  int frames = 0;   ///< frames with GT of this actor
  int matched = 0;  ///< of those, frames with a prediction to match
  std::array<int, kShelfParts> part_correct{};
  double mpjpe_sum_m = 0;  ///< Σ joint errors over the MPJPE joints
  int mpjpe_joints = 0;
  std::vector<PartScore> lost;  ///< every wrong part, in frame order

  int correct() const;
  double pcp() const;               ///< percent; NaN without frames
  double part_pcp(int part) const;  ///< percent of frames in which `part` was correct
  double group_pcp(const PartGroup& g) const;
  double mpjpe_mm() const;  ///< NaN without matches
};

struct ShelfPcpResult {
  std::vector<ActorPcp> actors;                               ///< every GT id seen, ascending
  double average = std::numeric_limits<double>::quiet_NaN();  ///< mean PCP of the present average_actors
  const ActorPcp* find(int id) const;
};

/// Mean distance (m) over the joints valid in both; +inf when none are shared.
double shelf_mean_distance(const ShelfPose& a, const ShelfPose& b);

/// Index of the prediction nearest to `gt` by shelf_mean_distance, or -1 when there is none.
int nearest_prediction(const ShelfPose& gt, const std::vector<ShelfPose>& pred);

/// The tested error and limit of each part of `pred` against `gt` (NaN error: an invalid end point);
/// a part is correct when error ≤ limit.
std::array<PartScore, kShelfParts> score_parts(const ShelfPose& gt, const ShelfPose& pred, double alpha = 0.5,
                                               PartTest test = PartTest::kAverage);

/// Whether each part of `pred` is correct against `gt` (an invalid end point makes a part wrong).
std::array<bool, kShelfParts> correct_parts(const ShelfPose& gt, const ShelfPose& pred, double alpha = 0.5,
                                            PartTest test = PartTest::kAverage);

ShelfPcpResult evaluate_shelf_pcp(const std::vector<PcpFrame>& frames, const ShelfPcpOptions& options = {});

}  // namespace edgescene::eval
