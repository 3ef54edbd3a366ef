#pragma once
// Stage 2: voxel filter, one centroid per occupied cell (docs/reference/original-system.md §3.9: 5 cm voxels in a ±10 m
// cube).
#include <Eigen/Core>
#include <span>
#include <vector>

namespace edgescene::sensor::cloud {

struct VoxelFilterOptions {
  double voxel = 0.05;      ///< m; paper §3.2 / docs/reference/original-system.md §3.9
  double half_extent = 10;  ///< m; points outside the ±10 m cube are dropped (docs/reference/original-system.md §3.9)
};

/// Centroids of the occupied voxels, in order of first occurrence (deterministic). `threads` (1: one;
/// ≤ 0: the hardware's count; at most 2 are used, and only from 2 · 65 536 points on) gives the
/// single-threaded result to the bit.
///
/// Written by hand rather than with PCL's VoxelGrid: an open-addressing table on packed 21-bit keys,
/// looked up only when the voxel changes from one point to the next (points from a depth image come
/// row by row, so ~5–10 consecutive points share a voxel). `bench cloud` measures it against PCL.
std::vector<Eigen::Vector3f> voxel_filter(std::span<const Eigen::Vector3f> points,
                                          const VoxelFilterOptions& options = {}, int threads = 1);

}  // namespace edgescene::sensor::cloud
