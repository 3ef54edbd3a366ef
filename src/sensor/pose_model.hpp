#pragma once
// The selectable top-down pose networks (`--pose-model`): MoveNet SinglePose Lightning (192², the live
// default: fastest) and Thunder (256², the same heads and COCO-17 joints, more accurate and slower),
// both fetched and converted by scripts/fetch_models. Timings and accuracy: docs/cameras.md.
#include <string>
#include <vector>

#include "sensor/movenet_pose.hpp"

namespace edgescene::sensor {

struct PoseModelInfo {
  std::string name;    ///< the `--pose-model` value
  std::string file;    ///< network file stem in the models directory (model_file picks the variant)
  int input_size = 0;  ///< square input, px
  std::string source;  ///< npm package that ships the TF.js graph
};

/// Every selectable pose model, the live sensors' default first.
const std::vector<PoseModelInfo>& pose_models();
/// The names of pose_models(), in order (for CLI checks and help).
std::vector<std::string> pose_model_names();
/// The model called `name`; throws std::invalid_argument listing the valid names when unknown.
const PoseModelInfo& find_pose_model(const std::string& name);
/// MoveNetOptions for model `name` in `models_dir` on `engine` (file and input size set, rest default).
MoveNetOptions movenet_options(const std::string& models_dir, const std::string& name, const EngineOptions& engine);

inline constexpr const char* kLivePoseModel = "lightning";  ///< live sensors: the fast one (docs/cameras.md)

}  // namespace edgescene::sensor
