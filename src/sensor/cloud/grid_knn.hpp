#pragma once
// Exact k-nearest-neighbour mean distances on a uniform grid of cells (the statistical outlier
// filter's inner loop). The chain's points are 5 cm voxel centroids, at most one per voxel, so the
// nearest neighbours of a point lie in a few cells around it: visiting cells in order of their lower
// distance bound and stopping once that bound exceeds the current k-th distance is exact and ~10×
// cheaper than a KD-tree query here (measured in docs/sensor.md). Works for any cloud: cells hold
// lists of points; a query whose neighbours lie farther than `max_shell` cells falls back to a KD-tree.
#include <Eigen/Core>
#include <span>
#include <vector>

namespace edgescene::sensor::cloud {

struct GridKnnOptions {
  double cell =
      0.10;  ///< m; any value is exact; 2 × the 5 cm voxel measured fastest (≤ 8 centroids a cell, docs/sensor.md)
  int max_ring = 3;    ///< the (2R+1)³ cube of cells visited nearest-bound first
  int max_shell = 24;  ///< then whole shells up to this many cells; beyond, a KD-tree (isolated points only)
  std::size_t max_cells = 1u << 22;  ///< dense grid cap (16 MB of offsets); the cell doubles until the box fits
  /// Threads for the queries: 1 = the single-threaded loop, ≤ 0 = the hardware's thread count. Any
  /// value gives bit-identical results (each query is answered by one thread, the same way).
  int threads = 1;
};

struct GridKnnStats {
  double cell = 0;             ///< m; the cell size used
  std::size_t cells = 0;       ///< cells of the padded dense grid
  std::size_t general = 0;     ///< queries not settled by the batched 3 × 3 × 3 block (general path)
  std::size_t shells = 0;      ///< queries that needed the shell search beyond max_ring
  std::size_t fallback = 0;    ///< queries answered by the KD-tree fallback
  std::size_t non_finite = 0;  ///< points with a non-finite coordinate (mean distance +inf)
  int threads = 1;             ///< threads used (at most one per 2 048 points)
};

/// For every point, the mean Euclidean distance to its `neighbours` nearest other points (fewer when
/// the cloud has fewer). Distances are summed in ascending order in float, exactly as the KD-tree
/// version did, so results are bit-identical to nanoflann's. Non-finite points get +inf and are not
/// anyone's neighbour.
std::vector<float> knn_mean_distances(std::span<const Eigen::Vector3f> points, int neighbours,
                                      const GridKnnOptions& options = {}, GridKnnStats* stats = nullptr);

}  // namespace edgescene::sensor::cloud
