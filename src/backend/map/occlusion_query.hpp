#pragma once
// Occlusion of a 3D joint in a camera's view, by ray traversal through the map (paper §3.4):
// occluded when the ray from the camera centre to the joint meets ≥ k occupied voxels, not counting
// the voxels right at the camera and those around the joint itself.
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "backend/map/voxel_map.hpp"
#include "backend/pose3d/feedback_builder.hpp"  // OcclusionQuery

namespace edgescene::map {

struct OcclusionOptions {
  int min_occupied = 2;  ///< paper §3.4: k = 2 occupied voxels
  double ignore_near_camera =
      1.0;  ///< m; docs/reference/original-system.md §4.3 skips the first 10 cells (1 m at 10 cm)
  double ignore_near_joint = 0.15;  ///< m; voxels whose centre is this close to the joint are the
                                    ///< person's own surroundings (the chair they sit on); original: 1 cell
  /// Jump column tiles with nothing stored at the ray's heights (traverse_tiles); false walks every voxel
  /// (traverse_voxels), which `bench map` times beside it. The flags differ only where a face tie after a
  /// jump breaks the other way (bench: 18 of 77 783 hall queries).
  bool jump_tiles = true;
};

/// True when the ray camera → joint is blocked. Prior voxels count as occupied; people never do
/// (person points are not in the map).
bool occluded(const VoxelMap& map, const Eigen::Vector3d& camera_center, const Eigen::Vector3d& joint,
              const OcclusionOptions& options = {});

/// All joints × all cameras of one frame: result[c * joints.size() + j] is 1 when joint j is occluded
/// in camera c.
std::vector<std::uint8_t> occluded_batch(const VoxelMap& map, std::span<const Eigen::Vector3d> camera_centers,
                                         std::span<const Eigen::Vector3d> joints, const OcclusionOptions& options = {});

/// Adapts the query to the pose backend's callback. The map is held by reference: it must outlive the
/// returned function (and not be written concurrently with its calls).
pose3d::OcclusionQuery make_occlusion_query(const VoxelMap& map, const OcclusionOptions& options = {});

}  // namespace edgescene::map
