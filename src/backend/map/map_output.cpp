#include "backend/map/map_output.hpp"

#include <cmath>

namespace edgescene::map {

std::vector<OutputVoxel> occupied_voxels(const VoxelMap& map, const MapOutputOptions& options) {
  std::vector<OutputVoxel> out;
  out.reserve(map.size());
  for (VoxelMap::Slot s = 0; s < map.size(); ++s) {
    if (!map.occupied(s)) continue;
    const VoxelState& st = map.state(s);
    if (!st.prior() && st.count < options.min_points) continue;
    const ClassProb b = map.best_class(s);
    if (b.cls == options.exclude_class && !st.prior()) continue;
    OutputVoxel v;
    v.key = map.key(s);
    v.position = st.count > 0 ? map.geometry(s).mean : map.center_of(map.index(s)).cast<float>();
    v.cls = b.cls;
    v.prob = b.prob;
    v.prior = st.prior();
    out.push_back(v);
  }
  return out;
}

bool MapPublisher::due(Stamp now) const { return !last_ || to_seconds(now - *last_) >= options_.min_period_s - 1e-9; }

std::optional<MapUpdate> MapPublisher::update(const VoxelMap& map, Stamp now) {
  if (!due(now)) return std::nullopt;
  MapUpdate u;
  u.stamp = now;
  u.voxels = occupied_voxels(map, options_);
  std::unordered_map<VoxelKey, OutputVoxel> current;
  current.reserve(u.voxels.size());
  for (const OutputVoxel& v : u.voxels) {
    current.emplace(v.key, v);
    const auto it = previous_.find(v.key);
    if (it == previous_.end() || it->second.cls != v.cls ||
        std::abs(it->second.prob - v.prob) >= options_.min_prob_change)
      u.changed.push_back(v);
  }
  for (const auto& [key, v] : previous_)
    if (!current.count(key)) u.removed.push_back(key);
  // Only what was reported counts as "previous": small drifts accumulate until they are reported.
  for (const OutputVoxel& v : u.changed) current[v.key] = v;
  for (auto& [key, v] : current) {
    const auto it = previous_.find(key);
    if (it != previous_.end() && it->second.cls == v.cls &&
        std::abs(it->second.prob - v.prob) < options_.min_prob_change)
      v = it->second;
  }
  previous_ = std::move(current);
  last_ = now;
  return u;
}

}  // namespace edgescene::map
