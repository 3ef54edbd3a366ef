#pragma once
// `edgescene mocap`: the full system offline on synchronised recordings. One real SensorNode per
// camera (CenterNet at its ~1 Hz, keypoint-tracked crops, batched MoveNet, feedback fusion) on the
// video's frames stamped with the video's own frame times; every view through BackendNode.push (the
// live sync, pose pipeline, tracker and feedback); each sensor gets the feedback of a frame set before
// its next frame, as over the network. Single-threaded and stamp-driven: two runs give the same bytes.
// Outputs: poses3d.jsonl, one OpenSim TRC per track, optional overlay PNGs (docs/cameras.md).
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "backend/backend_node.hpp"
#include "core/rig.hpp"
#include "sensor/inference_engine.hpp"
#include "sensor/sensor_node_options.hpp"

namespace edgescene::runtime {

/// Recordings: MoveNet Thunder, chosen on pose2sim-video (docs/cameras.md): reprojection median
/// 13.6 px against Lightning's 15.8 (p90 36.4 against 43.6), both participants tracked, bone CV within
/// 5 %, for 3.5–3.8× the CPU time per crop (22.0–26.8 against 5.8–7.6 ms); offline, accuracy is worth that.
inline constexpr const char* kMocapPoseModel = "thunder";

struct MocapOptions {
  std::string models_dir;                    ///< the converted networks (apps: --models, else third_party/models)
  sensor::EngineOptions engine;              ///< inference backend and threads (default: ONNX Runtime, 2 threads)
  std::string pose_model = kMocapPoseModel;  ///< sensor/pose_model.hpp name
  long max_frames = 0;                       ///< 0: until the shortest video ends
  std::filesystem::path out_dir;             ///< empty: no files written
  bool overlays = false;                     ///< PNG per view and frame in out_dir/overlays
  sensor::SensorNodeOptions sensor;          ///< defaults: the live sensor's
  BackendNodeOptions backend;                ///< defaults: the live backend's
  /// Called after each frame set (frames done, frames expected or 0 when unknown).
  std::function<void(long, long)> progress;
  /// Each view as its sensor produced it, and each fused frame set (`--mcap`, `--foxglove-port`).
  std::function<void(const PoseView&)> on_view;
  std::function<void(const pose3d::PoseFrameResult&)> on_result;
  /// One line per notice (order fallback, shortest video, cameras without video).
  std::function<void(const std::string&)> warn;
};

/// Runs the system over the videos (videos[i] is rig.cameras[i]'s, e.g. from match_videos) and
/// returns the summary (keys: docs/cameras.md). Throws std::runtime_error (one line) for an unreadable
/// video, a video whose size differs from its camera's, or no frame at all.
nlohmann::json run_mocap(const Rig& rig, const std::vector<std::filesystem::path>& videos, const MocapOptions& options);

}  // namespace edgescene::runtime
