#pragma once
// PCL's filter chain on the points of `bench cloud`: VoxelGrid (5 cm) then StatisticalOutlierRemoval
// (9 other neighbours, 0.5σ), the counterpart of the sensor's voxel and outlier filters. Built only when
// CMake found PCL (EDGESCENE_WITH_PCL=1 scripts/setup installs it); PCL's headers stay in the .cpp.
#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <vector>

namespace edgescene::bench {

struct PclFilterRun {
  double ms = 0;               ///< VoxelGrid + StatisticalOutlierRemoval, without building the input cloud
  std::size_t points_out = 0;  ///< points kept by both filters
};

/// True when this build has the PCL baseline.
bool pcl_available();

/// One run of the chain on `points`; nullopt when the build has no PCL.
std::optional<PclFilterRun> run_pcl_filters(const std::vector<Eigen::Vector3f>& points);

}  // namespace edgescene::bench
