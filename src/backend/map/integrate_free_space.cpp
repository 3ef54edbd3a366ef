// Integrator's free-space pass (paper §3.3): one ray per unique endpoint voxel of the frame, by
// crossing tests per stored voxel or by voxel walks (FreeSpaceOptions). Endpoints of this frame carry
// stamp == frame and are never freed by it; every other stored voxel gets at most one free update per
// frame. Runs once per frame: its own file, apart from the per-point loops of integrate.cpp.
#include <algorithm>
#include <cmath>
#include <functional>

#include "backend/map/integrate.hpp"
#include "backend/map/ray_traversal.hpp"

namespace edgescene::map {

namespace {

// Grazing-angle guard (IntegrateOptions::grazing_guard) for a ray running along `dir` and ending at
// `end` (world): true when it must not free the stored voxel `s` with surface normal `n`.
struct GrazingGuard {
  const VoxelMap& map;
  float cos_limit, plane_tol;
  bool operator()(VoxelMap::Slot s, const Eigen::Vector3f& n, const Eigen::Vector3f& dir,
                  const Eigen::Vector3f& end) const {
    return std::abs(dir.dot(n)) < cos_limit && std::abs(n.dot(end - map.geometry(s).mean)) < plane_tol;
  }
};

}  // namespace

void Integrator::free_space(VoxelMap& map, const Eigen::Isometry3d& T_world_sensor, std::uint32_t frame,
                            IntegrationStats& st) {
  const Eigen::Vector3d origin = T_world_sensor.translation() * (1.0 / map.resolution());  // voxel units
  bool crossings = prefer_crossing_tests(map, origin);
  if (crossings) crossings = bundle_.build(origin, endpoints_);
  st.crossing_tests_used = crossings;
  if (crossings)
    free_by_crossing_tests(map, T_world_sensor, frame, st);
  else
    free_by_walks(map, T_world_sensor, origin, frame, st);
  // Occupied → free: erase (the voxel's semantics are gone). Descending order keeps the pending
  // slot ids valid under swap-remove.
  std::sort(to_erase_.begin(), to_erase_.end(), std::greater<>());
  for (const VoxelMap::Slot s : to_erase_) map.erase(s);
  st.freed = to_erase_.size();
}

bool Integrator::prefer_crossing_tests(const VoxelMap& map, const Eigen::Vector3d& origin) const {
  const FreeSpaceOptions& fs = options_.free_space;
  if (fs.method != FreeSpaceOptions::Method::kAuto) return fs.method != FreeSpaceOptions::Method::kWalks;
  // Summed ray length in voxels (what the walks would step through), only as far as the decision needs.
  const double needed = static_cast<double>(map.size()) / std::max(fs.auto_scan_factor, 1e-9);
  double length = 0;
  for (std::size_t i = 0; i < endpoints_.size() && length < needed; ++i)
    length += (endpoints_[i].cast<double>() + Eigen::Vector3d::Constant(0.5) - origin).norm();
  return length >= needed;
}

// Per stored voxel that this frame has not hit and that is not prior: is it crossed by a ray that does
// not end in it? The first such ray the guard lets through frees it once.
void Integrator::free_by_crossing_tests(VoxelMap& map, const Eigen::Isometry3d& T_world_sensor, std::uint32_t frame,
                                        IntegrationStats& st) {
  const GrazingGuard grazing{map, options_.grazing_cos, options_.grazing_plane_distance};
  const double res = map.resolution();
  for (VoxelMap::Slot s = 0; s < map.size(); ++s) {
    VoxelState& vs = map.state(s);
    if (vs.stamp == frame || vs.prior()) continue;
    const VoxelIndex v = map.index(s);
    if (!bundle_.may_reach(v)) continue;  // out of every ray's reach: the common case in a large map
    ++st.probes;
    int normal = -1;  // unknown / 0 none / 1 in n
    Eigen::Vector3f n;
    st.visits += bundle_.for_each_crossing(v, [&](std::uint32_t i) {
      if (options_.grazing_guard) {
        if (normal < 0) normal = map.normal(s, &n) ? 1 : 0;
        if (normal == 1) {
          const Eigen::Vector3d e = (endpoints_[i].cast<double>() + Eigen::Vector3d::Constant(0.5)) * res;
          const Eigen::Vector3f dir = (e - T_world_sensor.translation()).normalized().cast<float>();
          if (grazing(s, n, dir, e.cast<float>())) {
            ++st.grazing_skipped;
            return true;  // another ray may still clearly pass through
          }
        }
      }
      vs.stamp = frame;
      if (map.miss(s)) to_erase_.push_back(s);
      return false;
    });
  }
}

// A voxel gets at most one free update per frame (it is stamped when freed). A ray that the guard stops
// leaves it unstamped: another ray of the frame that clearly passes through may still free it.
void Integrator::free_by_walks(VoxelMap& map, const Eigen::Isometry3d& T_world_sensor, const Eigen::Vector3d& origin,
                               std::uint32_t frame, IntegrationStats& st) {
  const GrazingGuard grazing{map, options_.grazing_cos, options_.grazing_plane_distance};
  const double res = map.resolution();
  // The ray being walked: its direction and endpoint feed the grazing guard of the stored voxels it meets.
  Eigen::Vector3f ray_dir = Eigen::Vector3f::UnitX(), ray_end = Eigen::Vector3f::Zero();
  auto visit_stored = [&](std::int32_t x, std::int32_t y, std::int32_t z) {
    ++st.probes;
    const VoxelMap::Slot s = map.find_key(pack_key(x, y, z));
    if (s == VoxelMap::kNoSlot) return true;
    VoxelState& vs = map.state(s);
    if (vs.stamp == frame) return true;
    if (vs.prior()) {  // prior voxels are never cleared by free space
      vs.stamp = frame;
      return true;
    }
    if (options_.grazing_guard) {
      Eigen::Vector3f n;
      if (map.normal(s, &n) && grazing(s, n, ray_dir, ray_end)) {
        ++st.grazing_skipped;
        return true;
      }
    }
    vs.stamp = frame;
    if (map.miss(s)) to_erase_.push_back(s);
    return true;
  };
  st.visits += cast_free_space<OccupancyFilter::kBlockShift>(
      origin, endpoints_, options_.free_space, walked_,
      [&](const VoxelIndex& end) {
        const Eigen::Vector3d e = (end.cast<double>() + Eigen::Vector3d::Constant(0.5)) * res;
        ray_end = e.cast<float>();
        ray_dir = (e - T_world_sensor.translation()).normalized().cast<float>();
      },
      [&](std::int32_t bx, std::int32_t by, std::int32_t bz) { return map.filter().block_empty(bx, by, bz); },
      [&](std::int32_t x, std::int32_t y, std::int32_t z) {
        if (!map.maybe_stored(x, y, z)) return true;  // the common case: certainly free space
        return visit_stored(x, y, z);
      });
}

}  // namespace edgescene::map
