#pragma once
// ZeroMQ transport (libzmq + cppzmq, kept out of this header): PUB/SUB sockets carrying two-frame
// messages [topic][payload], bounded queues (HWM) with drop counters, optional CurveZMQ with a ZAP
// handler that admits only authorised client public keys. Sockets are not thread-safe: each belongs to
// the thread that uses it; a Context may be shared.
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace edgescene::net {

/// A CurveZMQ key pair, Z85-encoded (40 characters each).
struct CurveKeys {
  std::string public_key, secret_key;
};
/// A fresh key pair (zmq_curve_keypair). Throws when libzmq was built without CURVE.
CurveKeys make_curve_keys();
/// Reads a key pair written by save_curve_keys (two lines: public, secret; the secret may be absent).
/// Throws when a file holding a secret is accessible by group or others (the fix: chmod 600 FILE).
CurveKeys load_curve_keys(const std::string& path);
/// Writes the pair, the file created mode 0600 (replacing `path` atomically when it exists).
void save_curve_keys(const CurveKeys& keys, const std::string& path);

/// One sensor key the backend admits, and the camera ids it may publish as (empty: any id).
struct AuthorisedKey {
  std::string public_key;               ///< Z85
  std::vector<std::string> camera_ids;  ///< empty: any camera id (the meaning of a bare key line)
};
/// Reads an `--authorised` file: either a key file written by `keygen` (its public key, any camera id), or
/// one line per key, `PUBLIC_KEY [id1,id2,...]` (blank lines and lines starting with '#' skipped). Throws
/// with the file name and line number on anything else.
std::vector<AuthorisedKey> read_authorised_file(const std::string& path);

/// How one socket authenticates. Server: the side that binds (backend); client: the side that connects.
struct CurveOptions {
  enum class Role { kServer, kClient } role = Role::kClient;
  CurveKeys own;                  ///< this socket's key pair
  std::string server_public_key;  ///< client only: the server's public key
};

/// Owns the ZeroMQ context and, when authorisation is on, the ZAP handler thread.
class Context {
 public:
  Context();
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
  /// Starts the ZAP handler: CURVE clients whose public key is not listed are refused (counted, and
  /// logged once per peer address). An admitted connection's messages carry its Z85 public key as their
  /// ZAP user id (Received::user_id), so the receiver can check what the key may publish.
  void authorise(std::vector<std::string> client_public_keys);
  long zap_accepted() const;
  long zap_refused() const;
  void* raw();  ///< the zmq context (for the implementation)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct SocketOptions {
  int hwm = 1000;     ///< messages queued per peer before sends fail (PUB) / messages are dropped (SUB); ≈ 30 s of
                      ///< one sensor's 30 Hz poses (measured: no loss at 50 sensors × 30 Hz on loopback)
  int linger_ms = 0;  ///< close at once: a dead peer must not block shutdown
  std::optional<CurveOptions> curve;
};

class Publisher {
 public:
  /// bind: true binds `endpoint` ("tcp://*:5556"), false connects ("tcp://host:5556").
  Publisher(Context& context, const std::string& endpoint, bool bind, const SocketOptions& options = {});
  ~Publisher();
  Publisher(Publisher&&) noexcept;
  /// Non-blocking: false (and counted) when a peer's queue is at the HWM.
  bool send(std::string_view topic, std::span<const std::uint8_t> payload);
  long sent() const { return sent_; }
  long dropped() const { return dropped_; }
  std::uint64_t bytes() const { return bytes_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  long sent_ = 0, dropped_ = 0;
  std::uint64_t bytes_ = 0;
};

struct Received {
  std::string topic;
  std::vector<std::uint8_t> payload;
  std::string user_id;  ///< the ZAP user id of the connection it came in on (CURVE: the sender's Z85 public key)
};

class Subscriber {
 public:
  Subscriber(Context& context, const std::string& endpoint, bool bind, const SocketOptions& options = {});
  ~Subscriber();
  Subscriber(Subscriber&&) noexcept;
  /// Topics are prefixes; "" subscribes to everything.
  void subscribe(const std::string& prefix);
  /// The next message, waiting at most timeout_ms (0 = poll); nullopt on timeout. Malformed multipart
  /// messages (not exactly two frames) are counted and skipped.
  std::optional<Received> receive(int timeout_ms);
  long malformed() const { return malformed_; }
  /// Waits at most timeout_ms until one of `subscribers` has a message; its index, or −1 on timeout.
  static int wait_any(std::span<Subscriber* const> subscribers, int timeout_ms);
  /// Waits like wait_any and fills `ready` with the indices of every subscriber that has a message (one
  /// poll for all, so that a thread serving many sockets drains them in one pass); false on timeout.
  static bool wait_ready(std::span<Subscriber* const> subscribers, int timeout_ms, std::vector<int>& ready);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  long malformed_ = 0;
};

/// The port of "tcp://HOST:PORT"; throws std::invalid_argument ("endpoint 'E': …") unless PORT is an
/// integer in 1..65535 (ZeroMQ would bind a 5-digit port modulo 65536, silently).
int endpoint_port(const std::string& endpoint);
/// "tcp://host:5555" → "tcp://host:5556" (the backend's feedback/output port is its listen port + 1);
/// throws as endpoint_port does, and for port 65535 (no port + 1).
std::string next_port(const std::string& endpoint);
/// "tcp://*:5555" → "tcp://127.0.0.1:5555" (what a local client connects to).
std::string connectable(const std::string& endpoint);

}  // namespace edgescene::net
