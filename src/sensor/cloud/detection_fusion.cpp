#include "sensor/cloud/detection_fusion.hpp"

#include <algorithm>
#include <cmath>

#include "core/log_prob.hpp"
#include "sensor/cloud/euclidean_cluster.hpp"
#include "sensor/cloud/parallel.hpp"

namespace edgescene::sensor::cloud {
namespace {

double area(const Eigen::Vector4d& b) { return std::max(0.0, b[2] - b[0]) * std::max(0.0, b[3] - b[1]); }
double overlap(const Eigen::Vector4d& a, const Eigen::Vector4d& b) {
  return std::max(0.0, std::min(a[2], b[2]) - std::max(a[0], b[0])) *
         std::max(0.0, std::min(a[3], b[3]) - std::max(a[1], b[1]));
}
bool contains(const Eigen::Vector4d& b, const Eigen::Vector2f& p) {
  return p.x() >= b[0] && p.x() <= b[2] && p.y() >= b[1] && p.y() <= b[3];
}

// One box: seed, cluster and the fusion into its own points' rows of probs.
void fuse_box(const DetectionFusionInput& in, const Detection& d, const std::vector<std::uint32_t>& m, int C,
              std::span<float> probs, const DetectionFusionOptions& o, DetectionFusionStats& stats) {
  if (m.empty()) return;
  const bool person = d.cls == in.person_class;
  // Seed: the 25 % range quantile among the agreeing points when there are enough, else among all.
  std::vector<std::uint32_t> pool;
  for (std::uint32_t i : m)
    if (in.seg_argmax[i] == d.cls) pool.push_back(i);
  if (pool.size() <= o.agree_fraction * m.size()) pool = m;
  std::vector<std::pair<float, std::uint32_t>> ranges;
  ranges.reserve(pool.size());
  for (std::uint32_t i : pool) ranges.emplace_back(in.points[i].norm(), i);
  const std::size_t q = std::min(ranges.size() - 1, static_cast<std::size_t>(o.seed_quantile * ranges.size()));
  std::nth_element(ranges.begin(), ranges.begin() + q, ranges.end());
  const std::uint32_t seed_global = ranges[q].second;
  std::vector<Eigen::Vector3f> sub;
  sub.reserve(m.size());
  std::uint32_t seed_local = 0;
  for (std::size_t k = 0; k < m.size(); ++k) {
    if (m[k] == seed_global) seed_local = static_cast<std::uint32_t>(k);
    sub.push_back(in.points[m[k]]);
  }
  ClusterTolerance tol{o.min_tolerance, in.rad_per_px, person ? o.person_factor : o.object_factor};
  const std::vector<std::uint32_t> cluster = grow_cluster(sub, seed_local, tol);
  std::vector<char> in_cluster(m.size(), 0);
  for (std::uint32_t k : cluster) in_cluster[k] = 1;
  const double cxb = 0.5 * (d.box[0] + d.box[2]), cyb = 0.5 * (d.box[1] + d.box[3]);
  const double sfac = d.source == DetectionSource::kThermal ? o.thermal_sigma : 0.5;
  std::vector<float> lrow(C), ll(C);
  const double sxb = std::max(1e-6, sfac * (d.box[2] - d.box[0])), syb = std::max(1e-6, sfac * (d.box[3] - d.box[1]));
  for (std::size_t k = 0; k < m.size(); ++k) {
    const std::uint32_t i = m[k];
    float* row = probs.data() + std::size_t(i) * C;
    if (!in_cluster[k]) {
      if (in.seg_argmax[i] == d.cls) {
        std::fill(row, row + C, 1.f / C);
        ++stats.cleared;
      }
      continue;
    }
    const double dx = (in.pixels[i].x() - cxb) / sxb, dy = (in.pixels[i].y() - cyb) / syb;
    const double w = std::min(d.score, 0.999) * std::exp(-0.5 * (dx * dx + dy * dy));
    if (w <= 1.0 / C || (!person && in.seg_argmax[i] == in.person_class)) continue;
    // Maximum-entropy distribution with w on the box class; Bayes product in log form.
    const float lw = std::log(static_cast<float>(w)), lo = std::log(static_cast<float>((1 - w) / (C - 1)));
    for (int c = 0; c < C; ++c) ll[c] = c == d.cls ? lw : lo;
    log_probs_from_probs({row, std::size_t(C)}, lrow);
    fuse_log_probs(lrow, ll);
    for (int c = 0; c < C; ++c) row[c] = std::exp(lrow[c]);
    ++stats.fused;
  }
}

}  // namespace

DetectionFusionStats fuse_detections(const DetectionFusionInput& in, const Detections& dets, int C,
                                     std::span<float> probs, const DetectionFusionOptions& o) {
  DetectionFusionStats stats;
  const std::size_t n = in.points.size();
  const int B = static_cast<int>(dets.size());
  if (B == 0 || n == 0) return stats;
  // Per box once (it was re-evaluated per point and box: a third of this stage's instructions).
  std::vector<char> ok(B);
  for (int b = 0; b < B; ++b) ok[b] = dets[b].cls >= 0 && dets[b].cls < C && area(dets[b].box) > 0 && dets[b].score > 0;
  auto usable = [&](int b) { return ok[b] != 0; };
  // replaces(b, a): a later box b takes a point from candidate a (different label, smaller, > 50 % inside a).
  std::vector<char> replaces(std::size_t(B) * B, 0);
  for (int a = 0; a < B; ++a)
    for (int b = a + 1; b < B; ++b)
      replaces[std::size_t(b) * B + a] = usable(a) && usable(b) && dets[b].cls != dets[a].cls &&
                                         area(dets[b].box) < area(dets[a].box) &&
                                         overlap(dets[a].box, dets[b].box) > o.contain_fraction * area(dets[b].box);
  // Each point's box: bands of points on T threads, concatenated in point order.
  const int T = thread_count(o.threads, n, 4096);
  std::vector<std::vector<std::vector<std::uint32_t>>> band(T, std::vector<std::vector<std::uint32_t>>(B));
  run_slices(T, [&](int t) {
    for (std::size_t i = n * t / T, e = n * (t + 1) / T; i < e; ++i) {
      if (!in.fixed.empty() && in.fixed[i]) continue;
      const Eigen::Vector2f& px = in.pixels[i];
      if (!px.allFinite()) continue;
      int cand = -1;
      for (int b = 0; b < B; ++b) {
        if (!usable(b) || !contains(dets[b].box, px)) continue;
        if (cand < 0 || replaces[std::size_t(b) * B + cand]) cand = b;
        if (dets[cand].cls == in.person_class) break;  // a person box wins and ends the search
      }
      if (cand >= 0) band[t][cand].push_back(static_cast<std::uint32_t>(i));
    }
  });
  std::vector<std::vector<std::uint32_t>> members = std::move(band[0]);
  for (int t = 1; t < T; ++t)
    for (int b = 0; b < B; ++b) members[b].insert(members[b].end(), band[t][b].begin(), band[t][b].end());
  // Boxes to threads, largest first onto the least loaded (a box's cost grows with its points); each
  // box writes only its own points' rows.
  std::vector<int> by_size(B), owner(B, 0);
  for (int b = 0; b < B; ++b) by_size[b] = b;
  std::stable_sort(by_size.begin(), by_size.end(), [&](int a, int b) { return members[a].size() > members[b].size(); });
  std::vector<std::size_t> load(T, 0);
  for (int b : by_size) {
    const int t = static_cast<int>(std::min_element(load.begin(), load.end()) - load.begin());
    owner[b] = t;
    load[t] += members[b].size();
  }
  std::vector<DetectionFusionStats> part(T);
  run_slices(T, [&](int t) {
    for (int b = 0; b < B; ++b)
      if (owner[b] == t) fuse_box(in, dets[b], members[b], C, probs, o, part[t]);
  });
  for (const DetectionFusionStats& p : part) {
    stats.fused += p.fused;
    stats.cleared += p.cleared;
  }
  return stats;
}

}  // namespace edgescene::sensor::cloud
