#pragma once
// The viewer's embedded HTTP + WebSocket server (websocketpp over standalone asio, header-only; kept out of
// this header). Serves the page (web/) and three.js (third_party/three, scripts/fetch_web) over HTTP and
// pushes JSON messages (viewer/scene_json.hpp) to every connected browser over a WebSocket on the same
// port. Runs its own I/O thread, which alone touches websocketpp's objects: broadcast() and stop() post
// to it, so both may be called from any thread. Access rules: viewer/request_guard.hpp.
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace edgescene::viewer {

struct ViewerOptions {
  int port = 8080;                 ///< `--viewer-port 8080`; 0 = any free port (tests)
  std::string bind = "127.0.0.1";  ///< loopback: nothing else can reach the page unless `--bind` says so
  /// Required on every HTTP request and the WebSocket upgrade when not empty (`?token=`, `Authorization:
  /// Bearer`, or the cookie the page gets); start() refuses a non-loopback bind without one.
  std::string token;
  std::string web_root;    ///< folder with index.html; empty = <source>/web
  std::string three_root;  ///< the three npm package folder; empty = <source>/third_party/three/package
};

class ViewerServer {
 public:
  explicit ViewerServer(const ViewerOptions& options = {});
  ~ViewerServer();
  ViewerServer(const ViewerServer&) = delete;
  ViewerServer& operator=(const ViewerServer&) = delete;

  /// Binds and starts the I/O thread. Throws std::runtime_error when the port cannot be bound, the
  /// address is not numeric, the token has characters a URL would need to encode, or the address is not
  /// loopback and no token is set.
  void start();
  /// Closes the listener and every client on the I/O thread, then joins it. Idempotent.
  void stop();
  /// The bound port (the real one when options.port was 0).
  int port() const;
  /// Sends a text message to every client (dropped for a client whose send buffer is over 4 MB).
  void broadcast(const std::string& json);
  /// Messages a new client gets first (scene description, last map), called on the I/O thread.
  void set_greeting(std::function<std::vector<std::string>()> greeting);
  int clients() const;
  /// True when three.js was found (the page cannot render without it).
  bool has_three() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace edgescene::viewer
