#include "eval/metrics/shelf_segments.hpp"

#include <map>

#include "eval/metrics/peer_comparison.hpp"

namespace edgescene::eval {

namespace {

constexpr std::array<ShelfSegment, kShelfSegments> kSegments = {{
    {"shoulder_width", 8, 9},
    {"hip_width", 2, 3},
    {"r_upper_arm", 8, 7},
    {"l_upper_arm", 9, 10},
    {"r_forearm", 7, 6},
    {"l_forearm", 10, 11},
    {"r_thigh", 2, 1},
    {"l_thigh", 3, 4},
    {"r_shank", 1, 0},
    {"l_shank", 4, 5},
}};

double length(const ShelfPose& p, const ShelfSegment& s) { return (p.joints.col(s.a) - p.joints.col(s.b)).norm(); }

}  // namespace

const std::array<ShelfSegment, kShelfSegments>& shelf_segments() { return kSegments; }

std::vector<ActorSegments> shelf_segment_lengths(const std::vector<PcpFrame>& frames) {
  struct Samples {
    std::array<std::vector<double>, kShelfSegments> ours, gt;
  };
  std::map<int, Samples> actors;
  for (const PcpFrame& fr : frames)
    for (const ShelfPose& gt : fr.gt) {
      Samples& a = actors[gt.id];
      const int m = nearest_prediction(gt, fr.pred);
      if (m < 0) continue;
      const ShelfPose& p = fr.pred[m];
      for (int k = 0; k < kShelfSegments; ++k) {
        const ShelfSegment& s = kSegments[k];
        if (!gt.valid[s.a] || !gt.valid[s.b] || !p.valid[s.a] || !p.valid[s.b]) continue;
        a.ours[k].push_back(length(p, s));
        a.gt[k].push_back(length(gt, s));
      }
    }
  std::vector<ActorSegments> out;
  for (const auto& [id, a] : actors) {
    ActorSegments r;
    r.id = id;
    for (int k = 0; k < kShelfSegments; ++k)
      r.segments[k] = {quantile(a.ours[k], 0.5), quantile(a.gt[k], 0.5), static_cast<int>(a.ours[k].size())};
    out.push_back(r);
  }
  return out;
}

}  // namespace edgescene::eval
