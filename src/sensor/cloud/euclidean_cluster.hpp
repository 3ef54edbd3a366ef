#pragma once
// Euclidean region growing from a seed point (docs/reference/original-system.md §3.9 step 6): the cluster takes every
// point within a range-dependent tolerance of a cluster point, so that only an object's own points inside a detection
// box take its class, not the wall or floor behind it.
#include <Eigen/Core>
#include <span>
#include <vector>

namespace edgescene::sensor::cloud {

struct ClusterTolerance {
  double min_tolerance = 0.05;  ///< m; lower bound of the tolerance (docs/reference/original-system.md §3.9)
  double rad_per_px = 0.0021;   ///< angular size of a depth pixel; the node sets 1/fy (original: 58°/H_depth)
  double factor = 1.5;          ///< 2.5 for persons, 1.5 for objects (docs/reference/original-system.md §3.9)
  /// max(min_tolerance, rad_per_px · range) · factor at a point at `range` metres.
  double at(double range) const;
};

/// Indices (into points) of the cluster grown from `seed`, ascending: j joins when d²(i, j) < r(i)² in
/// float for a member i (the KD-tree radius search's rule; a uniform grid finds the candidates).
/// Non-finite points never join.
std::vector<std::uint32_t> grow_cluster(std::span<const Eigen::Vector3f> points, std::uint32_t seed,
                                        const ClusterTolerance& tolerance);

}  // namespace edgescene::sensor::cloud
