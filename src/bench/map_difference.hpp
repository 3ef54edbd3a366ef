#pragma once
// How two voxel maps of the same input differ: `bench map` compares the default free-space method's map
// with the full traversal's.
#include <cstddef>

#include "backend/map/voxel_map.hpp"

namespace edgescene::bench {

struct MapDifference {
  std::size_t only_a = 0;          ///< voxels stored in a only
  std::size_t only_b = 0;          ///< voxels stored in b only
  std::size_t argmax_differs = 0;  ///< voxels stored in both whose most probable class differs
};

MapDifference compare_maps(const map::VoxelMap& a, const map::VoxelMap& b);

}  // namespace edgescene::bench
