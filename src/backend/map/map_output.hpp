#pragma once
// What the backend publishes to clients (viewer, sensors): the occupied voxels with their argmax class
// and probability, and the changes since the previous output, at most once per min_period
// (docs/reference/original-system.md §4.4: map rate ≤ 1 Hz). A pure function of the map and the stamps: no threads.
#include <Eigen/Core>
#include <optional>
#include <unordered_map>
#include <vector>

#include "backend/map/voxel_map.hpp"
#include "core/stamp.hpp"

namespace edgescene::map {

struct OutputVoxel {
  VoxelKey key = 0;
  Eigen::Vector3f position = Eigen::Vector3f::Zero();  ///< mean of the voxel's points (centre if none)
  int cls = -1;
  float prob = 0;
  bool prior = false;
};

struct MapOutputOptions {
  double min_period_s = 1.0;  ///< docs/reference/original-system.md §4.4: map output ≤ 1 Hz
  int min_points = 1;         ///< docs/reference/original-system.md §4.4: min_num_points_for_vis = 1
  int exclude_class =
      semantic::kPerson;  ///< docs/reference/original-system.md §4.4 excludes person (14 of 32) from the output
  float min_prob_change = 0.05f;  ///< a probability change below this is not reported as a change
};

/// The occupied voxels as clients see them (filtered by min_points and exclude_class; prior voxels
/// are always included).
std::vector<OutputVoxel> occupied_voxels(const VoxelMap& map, const MapOutputOptions& options = {});

struct MapUpdate {
  Stamp stamp = 0;
  std::vector<OutputVoxel> voxels;   ///< the full current set
  std::vector<OutputVoxel> changed;  ///< new voxels, and voxels whose class or probability changed
  std::vector<VoxelKey> removed;     ///< voxels in the previous output that are gone
};

class MapPublisher {
 public:
  explicit MapPublisher(const MapOutputOptions& options = {}) : options_(options) {}
  /// The next output when at least min_period has passed since the last one (or none was made yet),
  /// else nullopt.
  std::optional<MapUpdate> update(const VoxelMap& map, Stamp now);
  bool due(Stamp now) const;

 private:
  MapOutputOptions options_;
  std::optional<Stamp> last_;
  std::unordered_map<VoxelKey, OutputVoxel> previous_;
};

}  // namespace edgescene::map
