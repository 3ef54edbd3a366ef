#include "backend/map/occlusion_query.hpp"

#include "backend/map/ray_traversal.hpp"

#include <algorithm>
#include <cmath>

namespace edgescene::map {

bool occluded(const VoxelMap& map, const Eigen::Vector3d& camera_center, const Eigen::Vector3d& joint,
              const OcclusionOptions& options) {
  if (map.empty() || !camera_center.allFinite() || !joint.allFinite()) return false;
  const double res = map.resolution(), inv = 1.0 / res;
  const VoxelIndex end = map.index_of(joint);
  const VoxelIndex start = map.index_of(camera_center);
  if (!index_in_range(end.x(), end.y(), end.z()) || !index_in_range(start.x(), start.y(), start.z())) return false;
  const double near_cam2 = options.ignore_near_camera * options.ignore_near_camera;
  const double near_joint2 = options.ignore_near_joint * options.ignore_near_joint;
  int hits = 0;
  auto visit = [&](std::int32_t x, std::int32_t y, std::int32_t z) {
    if (!map.maybe_stored(x, y, z)) return true;
    const Eigen::Vector3d c = map.center_of({x, y, z});
    if ((c - camera_center).squaredNorm() < near_cam2 || (c - joint).squaredNorm() < near_joint2) return true;
    const VoxelMap::Slot s = map.find_key(pack_key(x, y, z));
    if (s != VoxelMap::kNoSlot && map.occupied(s)) ++hits;
    return hits < options.min_occupied;
  };
  const Eigen::Vector3d from = camera_center * inv;
  if (!options.jump_tiles) {  // every voxel of the segment, from the camera on
    traverse_voxels(from, end, visit);
    return hits >= options.min_occupied;
  }
  // Column tiles with nothing stored at the ray's heights are jumped (most of a ray through a hall's
  // open space). The walk starts where the segment is 1 m − half a voxel diagonal from the camera:
  // every voxel before has its centre within the ignored first metre (the camera's mount and wall).
  const OccupancyFilter& filter = map.filter();
  auto tile_empty = [&filter](std::int32_t tx, std::int32_t ty, std::int32_t z_lo, std::int32_t z_hi) {
    return filter.tile_empty(tx, ty, z_lo, z_hi);
  };
  const double length = (end.cast<double>() + Eigen::Vector3d::Constant(0.5) - from).norm() * res;
  const double skip = options.ignore_near_camera - 0.5 * std::sqrt(3.0) * res;
  const double t_begin = skip > 0 && length > 0 ? std::min(1.0, skip / length) : 0.0;
  traverse_tiles<OccupancyFilter::kTileShift>(from, end, tile_empty, visit, t_begin);
  return hits >= options.min_occupied;
}

std::vector<std::uint8_t> occluded_batch(const VoxelMap& map, std::span<const Eigen::Vector3d> cams,
                                         std::span<const Eigen::Vector3d> joints, const OcclusionOptions& options) {
  std::vector<std::uint8_t> out(cams.size() * joints.size(), 0);
  for (std::size_t c = 0; c < cams.size(); ++c)
    for (std::size_t j = 0; j < joints.size(); ++j)
      out[c * joints.size() + j] = occluded(map, cams[c], joints[j], options) ? 1 : 0;
  return out;
}

pose3d::OcclusionQuery make_occlusion_query(const VoxelMap& map, const OcclusionOptions& options) {
  return [&map, options](const Eigen::Vector3d& camera_center, const Eigen::Vector3d& joint) {
    return occluded(map, camera_center, joint, options);
  };
}

}  // namespace edgescene::map
