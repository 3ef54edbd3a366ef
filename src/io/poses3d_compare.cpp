#include "io/poses3d_compare.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "core/hungarian.hpp"

namespace edgescene::io {
namespace {

using Person = Poses3dFrame::Person;

/// Distances of the joints both persons have; empty when they share none.
std::vector<double> joint_distances(const Person& a, const Person& b) {
  std::vector<double> d;
  for (std::size_t j = 0; j < std::min(a.joints.size(), b.joints.size()); ++j)
    if (a.joints[j] && b.joints[j]) d.push_back((*a.joints[j] - *b.joints[j]).norm());
  return d;
}

double mean(const std::vector<double>& v) {
  if (v.empty()) return std::numeric_limits<double>::infinity();
  double s = 0;
  for (double x : v) s += x;
  return s / double(v.size());
}

}  // namespace

std::vector<int> long_tracks(const std::vector<Poses3dFrame>& frames, double fraction) {
  std::map<int, long> count;
  for (const auto& f : frames)
    for (const auto& p : f.persons) ++count[p.id];
  std::vector<int> ids;
  for (const auto& [id, n] : count)
    if (!frames.empty() && double(n) >= fraction * double(frames.size())) ids.push_back(id);
  return ids;
}

Poses3dComparison compare_poses3d(const std::vector<Poses3dFrame>& a, const std::vector<Poses3dFrame>& b,
                                  const Poses3dCompareOptions& o) {
  Poses3dComparison r;
  r.frames_a = long(a.size()), r.frames_b = long(b.size());
  r.long_tracks_a = int(long_tracks(a, o.long_track_fraction).size());
  r.long_tracks_b = int(long_tracks(b, o.long_track_fraction).size());
  std::vector<std::pair<Stamp, std::size_t>> a_by_stamp;
  for (std::size_t i = 0; i < a.size(); ++i) a_by_stamp.emplace_back(a[i].stamp, i);
  std::sort(a_by_stamp.begin(), a_by_stamp.end());
  std::vector<double> all;
  constexpr double kNoPair = 1e6;
  for (const Poses3dFrame& fb : b) {
    const Stamp s = Stamp(std::llround(double(fb.stamp - o.b_offset_ns) * o.b_scale)) + o.a_offset_ns;
    auto it = std::lower_bound(a_by_stamp.begin(), a_by_stamp.end(), std::make_pair(s, std::size_t(0)));
    const Poses3dFrame* fa = nullptr;
    Stamp best = o.tolerance_ns + 1;
    for (auto c : {it, it == a_by_stamp.begin() ? it : it - 1})
      if (c != a_by_stamp.end() && std::llabs(c->first - s) < best) best = std::llabs(c->first - s), fa = &a[c->second];
    if (!fa) continue;
    ++r.matched_frames;
    if (fa->persons.empty() || fb.persons.empty()) continue;
    Eigen::MatrixXd cost(fa->persons.size(), fb.persons.size());
    for (std::size_t i = 0; i < fa->persons.size(); ++i)
      for (std::size_t k = 0; k < fb.persons.size(); ++k)
        cost(i, k) = std::min(kNoPair, mean(joint_distances(fa->persons[i], fb.persons[k])));
    const std::vector<int> match = solve_assignment(cost, o.max_person_distance_m);
    for (std::size_t i = 0; i < match.size(); ++i) {
      if (match[i] < 0) continue;
      ++r.person_pairs;
      const auto d = joint_distances(fa->persons[i], fb.persons[std::size_t(match[i])]);
      all.insert(all.end(), d.begin(), d.end());
    }
  }
  r.joint_pairs = long(all.size());
  if (!all.empty()) {
    std::nth_element(all.begin(), all.begin() + long(all.size() / 2), all.end());
    r.median_joint_distance_m = all[all.size() / 2];
  }
  return r;
}

Poses3dComparison compare_poses3d(const std::filesystem::path& a, const std::filesystem::path& b,
                                  const Poses3dCompareOptions& o) {
  return compare_poses3d(read_poses3d(a), read_poses3d(b), o);
}

}  // namespace edgescene::io
