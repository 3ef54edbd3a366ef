#include "eval/metrics/track_bones.hpp"

#include <limits>

namespace edgescene::eval {

std::map<int, TrackBones> track_bone_lengths(const std::vector<std::vector<Person3D>>& frames) {
  const auto bones = bone_priors();
  std::map<int, std::vector<double>> sum;
  std::map<int, std::vector<int>> count;
  std::map<int, TrackBones> out;
  for (const auto& persons : frames)
    for (const Person3D& p : persons) {
      auto& s = sum[p.id];
      auto& n = count[p.id];
      s.resize(bones.size(), 0);
      n.resize(bones.size(), 0);
      ++out[p.id].frames;
      for (std::size_t b = 0; b < bones.size(); ++b)
        if (p.joints[bones[b].a].valid() && p.joints[bones[b].b].valid())
          s[b] += (p.joints[bones[b].a].pos - p.joints[bones[b].b].pos).norm(), ++n[b];
    }
  for (auto& [id, t] : out) {
    for (std::size_t b = 0; b < bones.size(); ++b)
      t.mean_m.push_back(count[id][b] ? sum[id][b] / count[id][b] : std::numeric_limits<double>::quiet_NaN());
    t.stature_m = estimated_stature(t.mean_m);
  }
  return out;
}

}  // namespace edgescene::eval
