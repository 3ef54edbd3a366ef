#pragma once
// Integration of one semantic point cloud into the voxel map (paper §3.3):
// transform → bin into voxels → Bayesian class fusion per voxel → occupancy hit per endpoint voxel →
// free space by 3D voxel traversal from the sensor origin to each unique endpoint voxel.
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "backend/map/free_space.hpp"
#include "backend/map/ray_bundle.hpp"
#include "backend/map/voxel_map.hpp"
#include "core/semantic_cloud.hpp"

namespace edgescene::map {

struct IntegrateOptions {
  double min_range = 0.3;   ///< m from the sensor; docs/reference/original-system.md §3.9 keeps depth in (0.3, 12) m
  double max_range = 12.0;  ///< m; docs/reference/original-system.md §3.9
  bool ray_cast = true;     ///< paper §3.3: free space by ray tracing (false = points only)
  /// How free space is found: crossing tests per stored voxel (default when the map is not huge; exact)
  /// or ray walks, with shared prefixes (approximate) or full traversal. free_space.hpp, docs/map.md.
  FreeSpaceOptions free_space;
  int person_class = semantic::kPerson;  ///< paper §3.3: never stored (−1 disables the rule)
  /// Grazing-angle guard (docs/reference/original-system.md §4.4, refined): a ray does not free a stored surface voxel
  /// when it runs nearly parallel to the voxel's surface (|dir·n| < grazing_cos) and ends on that same surface
  /// (endpoint within grazing_plane_distance of its plane) — the discretisation artefact of a surface
  /// seen at a shallow angle. Measured to help (tests, docs/map.md).
  bool grazing_guard = true;
  float grazing_cos = 0.3f;  ///< docs/reference/original-system.md §4.4: |cos| < 0.3, i.e. > 72.5° from the normal
  float grazing_plane_distance = 0.1f;  ///< m; one voxel: the ray ends on the surface it grazes
};

struct IntegrationStats {
  std::size_t points_in = 0;      ///< points in the cloud
  std::size_t points_fused = 0;   ///< points fused into voxels
  std::size_t nonfinite = 0;      ///< skipped: NaN/inf coordinates
  std::size_t out_of_range = 0;   ///< skipped: outside [min_range, max_range] or the key range
  std::size_t person_points = 0;  ///< skipped: argmax is the person class (still cast free-space rays)
  std::size_t bad_probs = 0;      ///< points whose probability row was unusable (treated as uniform)
  std::size_t endpoints = 0;      ///< unique endpoint voxels (rays cast to each when ray_cast)
  std::size_t new_voxels = 0;     ///< voxels created
  /// Free space by crossing tests (FreeSpaceOptions::Method): visits = ray–box tests, probes = stored
  /// voxels tested. By walks: visits = voxels traversed, probes = hash lookups (what the filter could not
  /// rule out).
  bool crossing_tests_used = false;
  std::size_t visits = 0;
  std::size_t probes = 0;
  std::size_t freed = 0;            ///< voxels that went occupied → free (erased, semantics lost)
  std::size_t grazing_skipped = 0;  ///< free updates skipped by the grazing-angle guard
};

/// Keeps the per-frame scratch buffers between calls; one per map writer.
class Integrator {
 public:
  explicit Integrator(const IntegrateOptions& options = {}) : options_(options) {}
  const IntegrateOptions& options() const { return options_; }
  IntegrateOptions& options() { return options_; }

  /// Integrates `cloud` (sensor frame) observed from `T_world_sensor`.
  /// Throws std::invalid_argument when the cloud's class count differs from the map's.
  IntegrationStats integrate(VoxelMap& map, const SemanticCloud& cloud, const Eigen::Isometry3d& T_world_sensor);

 private:
  // The steps of one integration, in order (integrate.cpp; the free-space pass in integrate_free_space.cpp).
  // N > 0: the class count fixed at compile time (unrolled loops); 0: map.num_classes().
  template <int N>
  IntegrationStats run(VoxelMap& map, const SemanticCloud& cloud, const Eigen::Isometry3d& T_world_sensor);
  struct VoxelBox {
    VoxelIndex lo, hi;  ///< the frame's voxels lie in [lo, hi]
  };
  /// The points in range, transformed, with their voxels (idx_, pts_); returns their count.
  std::size_t collect_points(const VoxelMap& map, const SemanticCloud& cloud, const Eigen::Isometry3d& T_world_sensor,
                             IntegrationStats& st, VoxelBox& box);
  /// Numbers the frame's voxels: rank_ (per valid point) and first_ (per voxel).
  void number_voxels(std::size_t n_valid, const VoxelBox& box);
  /// Per voxel: the product of its points' likelihoods (acc_) and their statistics (geo_).
  template <int N>
  void accumulate_points(const VoxelMap& map, const SemanticCloud& cloud, std::size_t n_valid, IntegrationStats& st);
  /// The frame's voxels into the map, and into endpoints_.
  template <int N>
  void store_voxels(VoxelMap& map, std::uint32_t frame, IntegrationStats& st);
  /// Free space along the rays to endpoints_: crossing tests or walks, then the erasures.
  void free_space(VoxelMap& map, const Eigen::Isometry3d& T_world_sensor, std::uint32_t frame, IntegrationStats& st);
  bool prefer_crossing_tests(const VoxelMap& map, const Eigen::Vector3d& origin) const;
  void free_by_crossing_tests(VoxelMap& map, const Eigen::Isometry3d& T_world_sensor, std::uint32_t frame,
                              IntegrationStats& st);
  void free_by_walks(VoxelMap& map, const Eigen::Isometry3d& T_world_sensor, const Eigen::Vector3d& origin,
                     std::uint32_t frame, IntegrationStats& st);
  IntegrateOptions options_;
  // Per valid point, in cloud order: voxel index, and its world position and cloud row.
  std::vector<VoxelIndex> idx_;
  struct ValidPoint {
    float x, y, z;      ///< world position
    std::uint32_t row;  ///< cloud row
  };
  std::vector<ValidPoint> pts_;
  std::vector<std::uint32_t> rank_;   ///< per valid point: the number of its voxel
  std::vector<std::uint32_t> first_;  ///< per voxel: its first valid point
  /// Per voxel of the frame: the point statistics (n, Σq, Σqqᵀ with q relative to the voxel's corner).
  struct VoxelSums {
    Eigen::Vector3f corner = Eigen::Vector3f::Zero();
    float s[10] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
    int since_rescale = 0;
  };
  std::vector<VoxelSums> geo_;
  std::vector<float> acc_;                        ///< per voxel: the product of its points' likelihoods (C floats)
  std::vector<VoxelMap::Slot> fused_slots_;       ///< the stored voxels of the frame, fused in one batch
  std::vector<std::uint64_t> items_, items_tmp_;  ///< (relative voxel key << 32) | valid-point number
  std::vector<std::uint32_t> hist_;               ///< radix sort histograms
  std::vector<std::uint32_t> grid_;  ///< dense numbering grid over the frame's voxel box (1 + voxel number; 0 free)
  std::vector<std::pair<VoxelKey, std::uint32_t>> wide_;  ///< fallback sort when the key does not fit
  std::vector<VoxelIndex> endpoints_;                     ///< unique endpoint voxels of the frame (rays cast to each)
  std::vector<VoxelMap::Slot> to_erase_;
  WalkedSet walked_;
  RayBundle bundle_;
};

/// One-shot form of Integrator::integrate.
IntegrationStats integrate(VoxelMap& map, const SemanticCloud& cloud, const Eigen::Isometry3d& T_world_sensor,
                           const IntegrateOptions& options = {});

/// The unique endpoint voxels that integrate() casts rays to (non-person and person points alike).
std::vector<VoxelIndex> unique_endpoints(const SemanticCloud& cloud, const Eigen::Isometry3d& T_world_sensor,
                                         double resolution, const IntegrateOptions& options = {});

/// The free space of one frame's rays under two walking modes, as sets of voxels visited inside the
/// blocks the map's filter cannot prove empty (elsewhere nothing is stored, so nothing can be freed).
struct FreeSpaceComparison {
  std::size_t exact = 0;          ///< voxels the full traversal walks
  std::size_t approx = 0;         ///< voxels the given mode walks
  std::size_t missed = 0;         ///< walked by the full traversal only
  std::size_t extra = 0;          ///< walked by the given mode only (boundary ties)
  std::size_t missed_stored = 0;  ///< of `missed`, voxels stored in the map (free updates lost)
};
FreeSpaceComparison compare_free_space(const VoxelMap& map, const Eigen::Vector3d& origin_world,
                                       const std::vector<VoxelIndex>& endpoints, const FreeSpaceOptions& options);

}  // namespace edgescene::map
