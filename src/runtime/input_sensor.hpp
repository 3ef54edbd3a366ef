#pragma once
// One smart edge sensor on real input (`edgescene sensor --input …`): SensorNode (CenterNet at ~1 Hz +
// keypoint-tracked crops, batched MoveNet, decoding, 2.5D keypoints when there is depth) on image
// files, a video, an RGB-D folder, an organised RGB-D cloud (.pcd), or a live camera / stream
// (io/frame_source.hpp: reopened with backoff when it drops). Writes the 2.5D poses as JSON, overlay
// PNGs and, with depth, the semantic clouds as PLY in the world frame. Extrinsics, in this order: the
// camera `id` of the rig file; a posed RGB-D folder's poses; else the floor of the first depth frame by
// RANSAC (z up). With a backend every frame goes through the networked sensor step
// (runtime/networked_sensor_loop.hpp): outputs out, feedback in, applied to the following frames.
#include <atomic>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/frame_source.hpp"
#include "net/sensor_link.hpp"
#include "sensor/inference_engine.hpp"
#include "sensor/pose_model.hpp"

namespace edgescene::runtime {

struct InputSensorOptions {
  std::vector<std::string> inputs;  ///< io::open_frame_source's inputs
  io::FrameSourceOptions source;
  std::string id = "sensor";  ///< this sensor's camera id (its camera in rig_file)
  std::string rig_file;       ///< empty: no rig (posed folder or RANSAC floor)
  std::string models_dir;     ///< the converted networks (sensor::model_file)
  sensor::EngineOptions engine;
  std::string pose_model = sensor::kLivePoseModel;  ///< sensor/pose_model.hpp: lightning (fastest) or thunder
  double cloud_period = -1;                         ///< s; < 0: SensorNodeOptions' default (1 Hz)
  std::string out_dir;                              ///< empty: no files
  /// true: every output goes to link.backend and its feedback is applied (runtime/networked_sensor_loop.hpp).
  bool networked = false;
  net::SensorLinkOptions link;
  std::size_t max_live_entries = 1000;  ///< per-frame entries kept for a live input's summary (it may run for days)
  int final_feedback_ms = 300;          ///< wait for the last frame's feedback in flight
  std::function<void(long frame)> progress;  ///< called before every frame (1-based)
  const std::atomic<bool>* stop = nullptr;
};

struct InputSensorResult {
  /// {"frames","persons","ms_per_frame","extrinsics","clouds","cloud_points","cloud_floor_points","poses":[…]},
  /// with "reconnects","gap_s","dropped_frames","error" for a live input, "playback" for a paced video and
  /// "network" with a backend.
  nlohmann::json summary;
  std::string source_error;  ///< why a live source stopped early; empty when it ended normally
};

/// Throws std::runtime_error for an input without frames, a rig without this camera or of another size.
InputSensorResult run_input_sensor(const InputSensorOptions& options);

}  // namespace edgescene::runtime
