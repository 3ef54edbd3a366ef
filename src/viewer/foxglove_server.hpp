#pragma once
// A live Foxglove WebSocket server (subprotocol `foxglove.websocket.v1`, foxglove/ws-protocol's spec):
// Foxglove or Lichtblick connect to ws://127.0.0.1:P and see the same ROS 2 channels (ros2msg schemas,
// cdr payloads) the MCAP recorder writes. On connect a client gets `serverInfo` and an `advertise` of
// every channel seen so far; a channel that first appears later is advertised to everyone then. Clients
// `subscribe` / `unsubscribe`; each message goes as a binary messageData frame (0x01, uint32 LE
// subscription id, uint64 LE log time ns, the CDR bytes) to each subscription of its channel. A latched
// channel (ROS 2's transient-local durability) keeps its last message and sends it to each new
// subscription at once, so a client that comes late sees the cameras and the map without waiting.
// websocketpp stays in the .cpp (its own C++17 TU); one I/O thread touches it, publish() posts to it.
// A slow client never blocks the caller: over max_buffered_bytes queued for it, its messages are
// dropped and counted; over max_pending posts waiting for the I/O thread, messages are dropped too.
#include <cstdint>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace edgescene::viewer {

struct FoxgloveOptions {
  int port = 8765;                 ///< `--foxglove-port`; 8765 is Foxglove's default; 0 = any free port
  std::string bind = "127.0.0.1";  ///< `--bind`: loopback unless said otherwise
  /// Required as `?token=T` (or `Authorization: Bearer T`) on the upgrade when not empty; start() refuses
  /// a non-loopback bind without one (the viewer's rule, viewer/request_guard.hpp).
  std::string token;
  std::string name = "edgescene";  ///< serverInfo's name
  /// Browser origins admitted besides this server's own pages (a missing Origin, i.e. a non-browser
  /// client, is always admitted): Foxglove's web app. Another page in a browser on this machine is
  /// refused unless the token is set and given.
  std::vector<std::string> allowed_origins = {"https://app.foxglove.dev", "https://studio.foxglove.dev"};
  std::size_t max_buffered_bytes = 8u << 20;  ///< per client: ≈ 2 s of a 20-sensor run's channels
  std::size_t max_pending = 4096;             ///< publish() posts not yet run by the I/O thread
};

class FoxgloveServer {
 public:
  explicit FoxgloveServer(const FoxgloveOptions& options = {});
  ~FoxgloveServer();
  FoxgloveServer(const FoxgloveServer&) = delete;
  FoxgloveServer& operator=(const FoxgloveServer&) = delete;
  /// Binds and starts the I/O thread. Throws std::runtime_error on a bad port, address or token, a
  /// non-loopback bind without a token, or when the port cannot be bound.
  void start();
  /// Closes every client and the listener on the I/O thread, joins it. Idempotent.
  void stop();
  int port() const;
  /// One message of `topic` (advertised with this schema the first time it is seen). Any thread.
  /// `latched`: keep it as the channel's last message for later subscriptions (the first call's value
  /// holds for the channel).
  void publish(const std::string& topic, const std::string& schema_name, const std::string& schema_text,
               std::uint64_t log_time_ns, std::vector<std::uint8_t> cdr, bool latched = false);
  /// {clients, channels, sent, sent_latched, dropped_slow_client, dropped_backlog, bad_requests};
  /// sent_latched counts the kept messages sent on subscribe (also counted in sent).
  nlohmann::json summary() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace edgescene::viewer
