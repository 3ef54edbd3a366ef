#pragma once
// Rig files: the project's YAML rig format (docs/reference/contract.md, docs/rig-format.md) and a loader
// that picks the importer for the data sets' calibration formats.
//
// Errors throw std::runtime_error "<file>: camera '<id>': <problem>".
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "core/calibration_import.hpp"
#include "core/rig.hpp"

namespace edgescene {

/// A secondary sensor rigidly attached to a camera (RGB-D depth stream, thermal camera).
struct SensorBlock {
  Eigen::Vector2i image_size{0, 0};
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Distortion distortion;
  /// Maps the sensor's frame into the camera's frame (rig keys T_camera_depth / T_camera_thermal).
  Eigen::Isometry3d T_camera_sensor = Eigen::Isometry3d::Identity();
};

/// The optional blocks of one rig entry.
struct SensorExtras {
  std::optional<SensorBlock> depth;
  std::optional<SensorBlock> thermal;
};

/// Extras by camera id; cameras without blocks have no entry.
using RigExtras = std::map<std::string, SensorExtras>;

/// Reads a YAML rig. `extras`, if given, receives the depth/thermal blocks.
Rig load_rig_yaml(const std::filesystem::path& path, RigExtras* extras = nullptr);
/// Parses YAML rig text; `source` names it in error messages.
Rig parse_rig_yaml(const std::string& text, const std::string& source, RigExtras* extras = nullptr);

/// Writes a YAML rig (numbers with 17 significant digits: load_rig_yaml gives back the same rig).
void save_rig_yaml(const Rig& rig, const std::filesystem::path& path, const RigExtras& extras = {});
std::string rig_to_yaml(const Rig& rig, const RigExtras& extras = {});

enum class RigFormat { kYaml, k4da, kVoxelPose, kPose2Sim, kPanoptic, kQualisys };

/// "yaml", "4da", "voxelpose", "pose2sim", "panoptic", "qualisys" ↔ RigFormat; throws on an unknown name.
RigFormat parse_rig_format(const std::string& name);
std::string to_string(RigFormat format);

/// Format of a file from its extension (.yaml/.yml, .toml) and, for JSON, its content:
/// {"cameras": [...]} → Panoptic, entries with "RT" → 4DA, entries with "R" and "T" → VoxelPose;
/// XML with a <calibration> root (Qualisys .qca.txt) → Qualisys.
RigFormat detect_rig_format(const std::filesystem::path& path);

struct RigLoadOptions {
  VoxelPoseOptions voxelpose;
  PanopticOptions panoptic;
  QualisysOptions qualisys;
};

/// Loads a rig in any supported format (detected by detect_rig_format()).
Rig load_rig(const std::filesystem::path& path, const RigLoadOptions& options = {});
/// Loads a rig in the given format.
Rig load_rig(const std::filesystem::path& path, RigFormat format, const RigLoadOptions& options = {});

/// Checks a rig as the loaders do (non-empty, unique ids, image sizes > 0, finite numbers,
/// K invertible with last row [0 0 1], rotation orthonormal); throws naming `source` and the camera.
void validate_rig(const Rig& rig, const std::string& source);

}  // namespace edgescene
