#pragma once
// One smart edge sensor on the network: its SensorNode and its SensorLink to the backend, and the one
// step every networked sensor runs, whatever its input — real frames through the CNNs (`sensor --input
// FILES --backend`, runtime/input_sensor.hpp) or the simulated hall (`sensor --input sim`, `demo`,
// `bench latency`, runtime/networked_sensor.hpp): take the feedback that has arrived (applied to the
// node on arrival), run the frame, publish its pose list (feedback delay: the last measured round trip)
// and its semantic cloud, count. ZeroMQ reconnects on its own: a backend that is down or restarting
// costs pose lists without feedback (counted: unanswered) and messages dropped at the socket (counted
// by the link), never a stall or a crash.
#include <memory>
#include <string>
#include <vector>

#include "core/system_clock.hpp"
#include "net/sensor_link.hpp"
#include "sensor/sensor_node.hpp"

namespace edgescene::runtime {

struct NetworkedSensorOptions {
  net::SensorLinkOptions link;  ///< backend endpoint, sockets, codec (defaults: net/sensor_link.hpp)
  /// false: feedback is matched and counted but not applied (precomputed outputs do not depend on it).
  bool apply_feedback = true;
};

/// What one sensor did on the network.
struct NetworkedSensorReport {
  std::string id;
  bool rgbd = false;
  net::SensorLinkStats stats;
  long bad_feedback = 0, lost_feedback = 0;  ///< feedback messages malformed / missing by sequence number
  long feedback_applied = 0;                 ///< feedback messages given to the node
  long feedback_used = 0;                    ///< frames that fused feedback (SensorCounters::feedback_used)
  long unanswered = 0;  ///< pose lists whose feedback had not come back when the next one went out (or at the end)
  double last_round_trip_s = -1;  ///< −1: no feedback matched a sent pose list
  std::vector<double> round_trips_ms;
  std::vector<net::LoopSample> loops;  ///< the same loops with stamps and clock readings (stage breakdown)
};

class NetworkedSensor {
 public:
  /// Connects to options.link.backend (ZeroMQ connects lazily: no backend need be up yet).
  NetworkedSensor(net::Context& context, sensor::SensorNode node, const NetworkedSensorOptions& options);

  const std::string& id() const { return link_->id(); }
  sensor::SensorNode& node() { return node_; }
  net::SensorLink& link() { return *link_; }
  net::Subscriber& feedback_socket() { return link_->feedback_socket(); }

  /// Takes every feedback that has arrived, waiting at most timeout_ms for the first; returns how many.
  int take_feedback(int timeout_ms);
  /// The frame through the node and its pose list published; the cloud stays in the output for
  /// publish_cloud (at once, or once the feedback is in: `run_sim_sensors`).
  sensor::SensorOutput process_and_publish(const sensor::SensorFrame& frame);
  sensor::SensorOutput process_and_publish(const sensor::HeatmapFrame& frame);
  /// The pose list, its feedback delay set to the last round trip when the node left it unset.
  bool publish_poses(PoseView& poses);
  bool publish_cloud(const SemanticCloud& cloud);
  /// Outputs encoded beforehand (net::encode_restampable), sent under `stamp`; feedback_delay < 0: the last round trip.
  bool publish_prepared_poses(net::Bytes& bytes, Stamp stamp, double feedback_delay);
  bool publish_prepared_cloud(net::Bytes& bytes, Stamp stamp);
  /// The last pose list published has not had its feedback yet.
  bool awaiting_feedback() const { return awaiting_ != 0; }
  NetworkedSensorReport report() const;

 private:
  sensor::SensorNode node_;
  std::unique_ptr<net::SensorLink> link_;
  bool apply_feedback_ = true;
  Stamp awaiting_ = 0;  ///< stamp of the pose list whose feedback is due; 0: none
  long unanswered_ = 0, feedback_applied_ = 0;
  void published(bool sent, Stamp stamp);
  sensor::SensorOutput publish_output(sensor::SensorOutput output);
};

}  // namespace edgescene::runtime
