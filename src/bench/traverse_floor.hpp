#pragma once
// The traversal floor of `bench map`: the voxel walks of the map's full traversal with no map access,
// i.e. what free space costs at the very least with this traversal.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "backend/map/voxel_key.hpp"

namespace edgescene::bench {

/// Walks (map/ray_traversal.hpp traverse_voxels) from the sensor origin to every endpoint voxel. Returns
/// the number of voxels visited; *checksum receives a value that depends on every visited index (keeps
/// the loop alive).
std::size_t traverse_floor(const Eigen::Vector3d& origin_world, double resolution,
                           const std::vector<map::VoxelIndex>& endpoints, std::uint64_t* checksum);

}  // namespace edgescene::bench
