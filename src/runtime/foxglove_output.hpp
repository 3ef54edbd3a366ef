#pragma once
// `--foxglove-port P`: the live Foxglove WebSocket server (viewer/foxglove_server.hpp) as a sink of the
// encoded ROS 2 messages (io/ros2_sink.hpp), so it shows exactly the channels an MCAP recording holds.
#include <nlohmann/json.hpp>

#include "io/ros2_sink.hpp"
#include "viewer/foxglove_server.hpp"

namespace edgescene::runtime {

class FoxgloveOutput : public io::Ros2Sink {
 public:
  /// Binds and starts the server (throws std::runtime_error as FoxgloveServer::start does).
  explicit FoxgloveOutput(const viewer::FoxgloveOptions& options);
  ~FoxgloveOutput() override;
  void write(const std::string& topic, const io::RosSchema& schema, std::uint64_t log_time_ns,
             const io::Bytes& cdr) override;
  void stop() { server_.stop(); }
  int port() const { return server_.port(); }
  nlohmann::json summary() const;

 private:
  viewer::FoxgloveServer server_;
};

/// The channels a late client needs at once and that change seldom, latched (kept, sent on subscribe):
/// `/tf` and `/<camera>/camera_info` (the rig, repeated each tf period) and `/semantic_map` (the latest
/// map, ≤ 1 Hz). Not the per-frame streams: an old skeleton shown late would be a wrong skeleton.
bool is_latched_topic(const std::string& topic);

/// ws://HOST:PORT (with ?token=T when one is set), HOST as the viewer's URL names it.
std::string foxglove_url(const std::string& bind, int port, const std::string& token);

}  // namespace edgescene::runtime
