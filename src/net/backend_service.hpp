#pragma once
// The backend's network adapter: sensors' pose lists and clouds come in on a SUB socket, go through
// the BackendNode, and the feedback (one topic per sensor), the fused persons and the map updates go
// out on a PUB socket at the listen port + 1. Single-threaded: run() or poll() on one thread. Without a
// Context (replay) it processes handed-in messages and publishes nothing.
#include <atomic>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <tuple>

#include "backend/backend_node.hpp"
#include "backend/cloud_queue.hpp"
#include "net/channel.hpp"
#include "net/stale_at_start.hpp"
#include "net/rejections.hpp"
#include "net/stamp_gate.hpp"

namespace edgescene::net {

struct BackendServiceOptions {
  std::string listen = "tcp://*:5555";  ///< sensors connect here; outputs go out on this port + 1
  SocketOptions sockets;
  double connected_timeout_s = 2.0;  ///< a sensor silent this long counts as disconnected (≫ 33 ms pose period)
  int delay_window = 600;            ///< reported feedback delays kept for the percentiles (20 s of one sensor)
  /// Clouds wait for the gap after a fused frame set (its feedback already sent), one per gap, so that a
  /// map integration (several ms, docs/map.md) never delays the 30 Hz pose loop. measured: docs/network.md
  bool defer_clouds = true;
  double idle_poses_s = 0.2;  ///< s of sensor clock without a fused frame: integrate clouds at once
  /// Clouds wait per sensor (newest kept, older ones counted as superseded) and are integrated round-robin
  /// across sensors, so that under overload every sensor still reaches the map.
  CloudQueueOptions cloud_queue;
  /// Bounds on incoming stamps (backend clock and each stream's own offset); rejected messages are counted.
  StampGateOptions stamps;
  /// CURVE on: the camera ids each admitted key (Z85) may publish as; an empty list: any id. Empty map: no
  /// binding (CURVE off). A message whose sender's key is missing here or not bound to its id is rejected.
  std::map<std::string, std::vector<std::string>> camera_ids_by_key;
  /// Points integrated per gap between frame sets: clouds are integrated in slices (ray casting is per
  /// point, so slicing changes only which points share a voxel bin). 20 RGB-D-heavy sensors send
  /// ≈ 10 × 37k points/s = 12k per 30 Hz gap (measured, docs/network.md): 16k keeps up with margin.
  int cloud_points_per_gap = 16384;
  /// > 0: keep the last this many LoopTraces (bench latency's per-stage breakdown); 0 = none (no cost).
  int trace_loops = 0;
  /// With sockets: frames stamped more than this many s before the backend's start are dropped and
  /// counted (stale_at_start()): the backlog queued during an outage (net/stale_at_start.hpp). 0 = off.
  double stale_at_start_s = kStaleAtStartLimitS;
};

/// One sensor's pose list through the backend, on this process's steady clock (ns): off the socket →
/// decoded → its frame set complete (the view that completed it decoded) → fusion and feedback built
/// (BackendNode::push returned) → this sensor's feedback handed to ZeroMQ. Joined with the sensor's
/// LoopSample by (camera_id, stamp) when both run in one process (bench latency).
struct LoopTrace {
  std::string camera_id;
  Stamp stamp = 0;
  std::int64_t received_ns = 0, decoded_ns = 0, complete_ns = 0, fused_ns = 0, sent_ns = 0;
};

struct SensorTraffic {
  long poses = 0, clouds = 0;
  std::uint64_t pose_bytes = 0, cloud_bytes = 0;
  std::int64_t first_seen_ns = 0, last_seen_ns = 0;  ///< steady clock of this process
};

class BackendService {
 public:
  /// context null: no sockets (replay / tests).
  BackendService(BackendNode& node, Context* context, const BackendServiceOptions& options = {});
  ~BackendService();

  /// Waits at most timeout_ms for one message and handles it; false on timeout.
  bool poll(int timeout_ms);
  /// Runs until `stop` becomes true.
  void run(const std::atomic<bool>& stop);
  /// Handles one raw message as if it had arrived now (replay). Bad messages are counted and dropped.
  void handle(Received raw);

  std::function<void(const pose3d::PoseFrameResult&)> on_result;  ///< every fused frame set
  std::function<void(const map::MapUpdate&)> on_map;              ///< every map output
  /// Every raw message as it arrives, before decoding (the recorder).
  void set_tap(std::function<void(const Received&)> tap) { tap_ = std::move(tap); }

  const ReceiverStats& receiver_stats() const { return receiver_stats_; }
  const std::map<std::string, SensorTraffic>& sensors() const { return sensors_; }
  int connected(std::int64_t now_steady_ns) const;
  long fused_frames() const { return fused_frames_; }
  /// Frames dropped because they were stamped before the backend started (options.stale_at_start_s).
  long stale_at_start() const { return stale_at_start_; }
  long clouds_integrated() const { return clouds_integrated_; }
  /// Clouds that never reached the map because a newer one of the same sensor replaced them while waiting.
  long clouds_superseded() const { return queue_.superseded(); }
  /// The longest time (s, steady clock) one sensor's clouds went without reaching the map: between two of
  /// its integrated clouds, from its first cloud's arrival to its first integration, or (still open) from
  /// its last integration to `now` while a newer cloud of it waits. 0 when no clouds.
  double cloud_gap_max_s(std::int64_t now_steady_ns) const;
  /// Messages refused, by reason (malformed_frames read from the socket).
  Rejections rejections() const;
  /// Pose lists dropped by the frame sync: arrived after their frame set was emitted, or queue overflow.
  long stale_views() const;
  double integrate_ms_total() const { return integrate_ms_; }
  /// Cloud points inside tracked persons' bodies, integrated as person points (backend/person_mask.hpp).
  long masked_points() const { return masked_points_; }
  double integrate_ms_max() const { return integrate_ms_max_; }
  /// Integrates every pending cloud now (end of a run / replay).
  void flush_clouds();
  long feedback_sent() const;
  long output_dropped() const;
  /// Percentile (0..1) of the feedback round-trip delays the sensors reported (ms); −1 when none.
  double reported_delay_ms(double q) const;
  /// The last options.trace_loops loops (oldest first).
  const std::deque<LoopTrace>& loop_traces() const { return traces_; }
  /// Map outputs built (each at most once per MapOutputOptions::min_period_s of sensor time).
  long map_updates() const { return map_updates_; }
  double map_update_ms_max() const { return map_update_ms_max_; }
  /// Deferred occlusion flags (pose.deferred_occlusion): time after each frame set's feedback.
  double occlusion_ms_max() const { return occlusion_ms_max_; }
  double occlusion_ms_total() const { return occlusion_ms_total_; }
  BackendNode& node() { return node_; }

 private:
  void process(Incoming in);
  bool drop_stale_at_start(const Incoming& in);
  /// The checks a message passes before it touches any state (sequence, traffic, fusion); false: counted.
  bool admit(const Incoming& in);
  void reject(long& counter, const char* why, const Incoming& in);
  void process_poses(const Incoming& in, const PoseView& view, std::int64_t now);
  void process_cloud(const Incoming& in, SemanticCloud cloud, std::int64_t now);
  void integrate_slice(std::size_t max_points);
  void publish_map_update();
  BackendNode& node_;
  BackendServiceOptions options_;
  std::unique_ptr<Subscriber> sub_;
  std::unique_ptr<Publisher> pub_;
  std::unique_ptr<MessageReceiver> receiver_;
  std::unique_ptr<MessageSender> sender_;
  std::function<void(const Received&)> tap_;
  ReceiverStats receiver_stats_;
  std::map<std::string, SensorTraffic> sensors_;
  std::deque<double> delays_ms_;
  Stamp latest_stamp_ = 0;
  Stamp start_clock_ns_ = 0;  // system clock at construction (0: no stale-at-start check)
  long stale_at_start_ = 0;
  long fused_frames_ = 0;
  CloudQueue queue_;
  std::optional<SemanticCloud> current_;  // the cloud being integrated, slice by slice
  Stamp last_fused_stamp_ = 0;      // decisions on stamps, not arrival times: a replay integrates at the same points
  std::size_t pending_offset_ = 0;  // points of current_ already integrated
  long clouds_integrated_ = 0;
  struct CloudGap {
    std::int64_t last_integrated_ns = 0, last_received_ns = 0;
    double max_gap_s = 0;
  };
  std::map<std::string, CloudGap> cloud_gaps_;
  StampGate gate_;
  Rejections rejected_;
  std::map<std::string, bool> logged_reasons_;  // each reason said once on stderr
  double integrate_ms_ = 0, integrate_ms_max_ = 0;
  long masked_points_ = 0;
  long map_updates_ = 0;
  double map_update_ms_max_ = 0;
  double occlusion_ms_max_ = 0, occlusion_ms_total_ = 0;
  // Tracing only: each sensor's recent pose lists (stamp → off the socket, decoded), and the traces.
  std::map<std::string, std::deque<std::tuple<Stamp, std::int64_t, std::int64_t>>> arrivals_;
  std::deque<LoopTrace> traces_;
};

/// Steady-clock nanoseconds (this process's monotonic clock).
std::int64_t steady_ns();

}  // namespace edgescene::net
