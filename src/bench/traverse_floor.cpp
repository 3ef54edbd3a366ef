#include "bench/traverse_floor.hpp"

#include "backend/map/ray_traversal.hpp"

namespace edgescene::bench {

std::size_t traverse_floor(const Eigen::Vector3d& origin_world, double resolution,
                           const std::vector<map::VoxelIndex>& endpoints, std::uint64_t* checksum) {
  const Eigen::Vector3d origin = origin_world / resolution;
  std::size_t visits = 0;
  std::uint64_t h = 0;
  for (const map::VoxelIndex& e : endpoints) {
    visits += map::traverse_voxels(origin, e, [&](std::int32_t x, std::int32_t y, std::int32_t z) {
      h += static_cast<std::uint64_t>(x) * 73856093u ^ static_cast<std::uint64_t>(y) * 19349663u ^
           static_cast<std::uint64_t>(z) * 83492791u;
      return true;
    });
  }
  if (checksum) *checksum = h;
  return visits;
}

}  // namespace edgescene::bench
