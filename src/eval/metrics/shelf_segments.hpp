#pragma once
// Segment lengths of fused Shelf-14 poses against the ground truth: for each ground-truth actor, the
// median over its frames of each limb's length and of the shoulder and hip widths, in the prediction
// matched to it (the nearest, as the PCP protocol matches) and in the ground truth. A systematic
// difference says what the segment-based PCP cannot: whether a method's body is too narrow or too
// long, and by how much.
#include <array>
#include <vector>

#include "eval/metrics/shelf_pcp.hpp"

namespace edgescene::eval {

struct ShelfSegment {
  const char* name;
  int a, b;  ///< Shelf-14 joints
};
constexpr int kShelfSegments = 10;
const std::array<ShelfSegment, kShelfSegments>& shelf_segments();

struct SegmentLength {
  double ours_m = 0, gt_m = 0;  ///< medians over the frames where both have the segment (NaN when none)
  int frames = 0;
};

struct ActorSegments {
  int id = -1;  ///< ground-truth id
  std::array<SegmentLength, kShelfSegments> segments;
};

/// One entry per ground-truth actor, in id order.
std::vector<ActorSegments> shelf_segment_lengths(const std::vector<PcpFrame>& frames);

}  // namespace edgescene::eval
