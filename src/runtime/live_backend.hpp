#pragma once
// A running backend process (`backend`, `demo`, `bench latency`): BackendNode + the network service on
// its own thread, optionally the viewer (HTTP + WebSocket) and a recorder of every incoming message.
// Status (sensors connected, rates, latency) goes to the viewer once per second and to status().
#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

#include "backend/backend_node.hpp"
#include "runtime/foxglove_output.hpp"
#include "runtime/mcap_output.hpp"
#include "net/backend_service.hpp"
#include "viewer/scene_json.hpp"

namespace edgescene::net {
class Recorder;
}

namespace edgescene::runtime {

struct LiveBackendOptions {
  net::BackendServiceOptions service;
  BackendNodeOptions node;
  int viewer_port = -1;                   ///< −1: no viewer; 0: any free port
  std::string viewer_bind = "127.0.0.1";  ///< viewer::ViewerOptions::bind (`--bind`)
  std::string viewer_token;               ///< viewer::ViewerOptions::token (`--viewer-token`)
  std::string record;                     ///< file to record every incoming message to; empty = none
  std::string mcap;  ///< MCAP file of the outputs and sensor messages (runtime/mcap_output.hpp); empty = none
  /// Live Foxglove WebSocket of the same channels (runtime/foxglove_output.hpp) on viewer_bind, with
  /// viewer_token; −1: none; 0: any free port.
  int foxglove_port = -1;
  /// CURVE on when service.sockets.curve is set: the keys admitted, each bound to the camera ids it may publish as.
  std::vector<net::AuthorisedKey> authorised_keys;
  double viewer_map_period_s = 3;  ///< full map to the viewer (≈ 2 MB of JSON for a furnished hall; display only)
  double persons_hz = 15;          ///< skeleton updates to the viewer (display only; the browser needs no 30 Hz)
  /// Map snapshot written every snapshot_period_s while running, on the backend thread between frame
  /// sets (atomic rename: a reader never sees a torn file). Empty path or period ≤ 0: none while running.
  std::string snapshot;
  double snapshot_period_s = 0;
};

/// The help text of `--deferred-occlusion` (backend, bench latency): PosePipelineOptions::deferred_occlusion.
inline constexpr const char* kDeferredOcclusionHelp =
    "Occlusion flags computed after each frame set's feedback went out, for the next one: the ray casts leave "
    "the loop's critical path, the flags are one frame set old (PosePipelineOptions::deferred_occlusion)";

class LiveBackend {
 public:
  LiveBackend(Rig rig, const LiveBackendOptions& options, const map::VoxelMap* prior = nullptr);
  ~LiveBackend();
  void start();
  void stop();
  /// Called on the backend thread with every fused frame set, after its feedback went out.
  void on_result(std::function<void(const pose3d::PoseFrameResult&)> f) { extra_result_ = std::move(f); }
  int viewer_port() const;
  /// ws://HOST:PORT of the Foxglove server; empty without one.
  std::string foxglove_url() const;
  /// Where to open the viewer: http://HOST:PORT/ (with ?token=T when one is set); empty without a viewer.
  std::string viewer_url() const;
  viewer::Status status() const;
  /// Results of the run: traffic per sensor, receive counters, map size (and `mcap`, after stop()).
  nlohmann::json summary() const;
  /// Only after stop().
  BackendNode& node() { return node_; }
  net::BackendService& service() { return *service_; }

 private:
  void make_status();
  void start_viewer();
  std::shared_ptr<net::Recorder> start_outputs();
  /// Per sensor: its viewer status (rates since the last status, connected) into `status`; returns the summary's
  /// "sensors".
  nlohmann::json sensor_status(std::int64_t now, double dt, viewer::Status& status);
  nlohmann::json run_summary(std::int64_t now, double run_s, nlohmann::json sensors, nlohmann::json rejected,
                             long dropped) const;
  Rig rig_;
  LiveBackendOptions options_;
  BackendNode node_;
  std::unique_ptr<net::Context> ctx_;
  std::unique_ptr<net::BackendService> service_;
  struct Viewer;
  std::unique_ptr<Viewer> viewer_;
  std::function<void(const pose3d::PoseFrameResult&)> extra_result_;
  std::unique_ptr<FoxgloveOutput> foxglove_;  ///< before mcap_: outlives the writer thread that feeds it
  std::shared_ptr<McapOutput> mcap_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  viewer::Status status_;
  nlohmann::json summary_;
  void save_periodic_snapshot();
  std::int64_t started_ns_ = 0, last_status_ns_ = 0, last_persons_ns_ = 0, last_map_ns_ = 0, last_snapshot_ns_ = 0;
  std::thread snapshot_writer_;  ///< writes the encoded map to disk off the backend thread
  std::atomic<long> snapshots_{0}, snapshot_errors_{0};
  double snapshot_ms_max_ = 0;  ///< the backend thread's pause: encoding the map
  long last_fused_ = 0;
  bool said_stale_ = false;
  std::map<std::string, std::pair<long, long>> last_counts_;
  std::map<std::string, std::uint64_t> last_bytes_;
  std::string last_map_json_;
};

/// The help texts of the viewer's access options (backend, demo): viewer::ViewerOptions::bind and token.
inline constexpr const char* kViewerBindHelp =
    "Address the viewer listens on (default 127.0.0.1: this machine only); a non-loopback address needs --viewer-token";
inline constexpr const char* kFoxglovePortHelp =
    "Live Foxglove WebSocket (foxglove.websocket.v1) of the MCAP channels on --bind (0: any free port, -1: none; "
    "docs/interop.md)";
inline constexpr const char* kViewerTokenHelp =
    "Token every viewer request must carry (open http://HOST:PORT/?token=T; or Authorization: Bearer T); "
    "A-Z a-z 0-9 - . _ ~";

/// Set by SIGINT / SIGTERM once install_stop_signals() ran.
const std::atomic<bool>& stop_requested();
void install_stop_signals();

}  // namespace edgescene::runtime
