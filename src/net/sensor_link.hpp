#pragma once
// One sensor's side of the network: PUB of its pose lists and clouds to the backend (connect), SUB of
// its own feedback topic (connect to the backend's listen port + 1). Measures the loop latency of every
// pose list that comes back as feedback (publish → backend → feedback received) on this process's
// steady clock, matched by the echoed stamp.
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "net/channel.hpp"

namespace edgescene::net {

struct SensorLinkOptions {
  std::string backend = "tcp://127.0.0.1:5555";  ///< the backend's listen endpoint
  SocketOptions sockets;
  CodecOptions codec;  ///< how pose lists and clouds are encoded (defaults: codec.hpp)
  int pending = 64;    ///< sent stamps remembered for the round trip (2 s at 30 Hz ≫ any sane loop delay)
};

/// One pose list's loop on this process's steady clock: published → its feedback taken off the socket.
struct LoopSample {
  Stamp stamp = 0;  ///< the pose list's stamp (echoed by the feedback)
  std::int64_t sent_ns = 0, received_ns = 0;
};

struct SensorLinkStats {
  long poses_sent = 0, clouds_sent = 0, dropped = 0, feedback = 0, unmatched_feedback = 0;
  std::uint64_t pose_bytes = 0, cloud_bytes = 0;
};

class SensorLink {
 public:
  SensorLink(Context& context, std::string sensor_id, const SensorLinkOptions& options = {});
  ~SensorLink();
  const std::string& id() const { return id_; }

  bool send(const PoseView& view);
  bool send(const SemanticCloud& cloud);
  /// A pose list / cloud prepared with encode_restampable, sent under `stamp` (no encoding at send time);
  /// the pose list reports `feedback_delay` (s, −1 = none).
  bool send_prepared_poses(Bytes& bytes, Stamp stamp, double feedback_delay);
  bool send_prepared_cloud(Bytes& bytes, Stamp stamp);
  /// The next feedback within timeout_ms (bad messages counted and skipped); updates the round trip.
  std::optional<Feedback> poll_feedback(int timeout_ms);
  Subscriber& feedback_socket() { return *sub_; }

  /// Last loop latency (s), −1 before any feedback matched a sent stamp.
  double last_round_trip() const { return last_rtt_; }
  /// Every loop latency measured so far (ms).
  const std::vector<double>& round_trips_ms() const { return rtts_ms_; }
  /// The same loops with their stamps and clock readings (to join with the backend's LoopTrace).
  const std::vector<LoopSample>& loops() const { return loops_; }
  void clear_round_trips() { rtts_ms_.clear(), loops_.clear(); }
  const SensorLinkStats& stats() const { return stats_; }
  const ReceiverStats& feedback_stats() const { return receiver_->stats(); }

 private:
  std::string id_;
  SensorLinkOptions options_;
  std::unique_ptr<Publisher> pub_;
  std::unique_ptr<Subscriber> sub_;
  std::unique_ptr<MessageSender> sender_;
  std::unique_ptr<MessageReceiver> receiver_;
  std::deque<std::pair<Stamp, std::int64_t>> sent_;  // (pose stamp, steady ns at send)
  double last_rtt_ = -1;
  std::vector<double> rtts_ms_;
  std::vector<LoopSample> loops_;
  SensorLinkStats stats_;
  void sent_poses(Stamp stamp, std::int64_t now);
};

}  // namespace edgescene::net
