#pragma once
// Typed messages over the transport: the sender numbers each topic's messages and encodes them; the
// receiver decodes (verifier always on), drops and counts bad messages, and counts lost messages from
// sequence gaps (a sequence that starts again from a lower number is a restarted publisher, not loss).
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "net/codec.hpp"
#include "net/transport.hpp"

namespace edgescene::net {

/// Topic names: sensors publish poses/<id> and cloud/<id>; the backend publishes feedback/<id>/ (the
/// trailing '/' keeps ZeroMQ's prefix match from sending cam_1's feedback to cam_10), persons and map.
std::string poses_topic(const std::string& sensor_id);
std::string cloud_topic(const std::string& sensor_id);
std::string feedback_topic(const std::string& sensor_id);
inline const char* kPersonsTopic = "persons";
inline const char* kMapTopic = "map";

class MessageSender {
 public:
  explicit MessageSender(Publisher& publisher, const CodecOptions& options = {});
  /// Encodes with the topic's next sequence number and `now` (sender clock); false when dropped at the HWM.
  bool send(const std::string& topic, const Body& body, Stamp now);
  /// Sends a buffer from encode_restampable with its header rewritten (the topic's next sequence number,
  /// `now`) and its stamp set to `stamp`: no encoding at send time. False when dropped at the HWM; throws
  /// std::invalid_argument for a buffer that encode_restampable did not make.
  bool send_prepared(const std::string& topic, Bytes& bytes, Stamp stamp, Stamp now,
                     std::optional<double> feedback_delay = std::nullopt);
  /// Bytes (topic + payload) of the last successful send.
  std::size_t last_bytes() const { return last_bytes_; }
  Publisher& publisher() { return publisher_; }

 private:
  Publisher& publisher_;
  CodecOptions options_;
  std::map<std::string, std::uint64_t> seq_;
  std::size_t last_bytes_ = 0;
};

struct Incoming {
  std::string topic;
  Message message;
  std::size_t bytes = 0;         ///< topic + payload
  std::int64_t received_ns = 0;  ///< steady clock when the raw message was taken off the socket (before decoding)
  std::string user_id;           ///< Received::user_id (CURVE: the sender's public key)
};

struct ReceiverStats {
  long received = 0;   ///< valid messages
  long bad = 0;        ///< rejected by the verifier or the content checks
  long lost = 0;       ///< sequence gaps (after each publisher's first message seen)
  long restarts = 0;   ///< publishers whose sequence started again
  long seq_jumps = 0;  ///< gaps over kMaxSequenceGap: counted here, not as loss
  std::uint64_t bytes = 0;
  std::string last_error;
};

/// A sequence gap larger than this (10 min of a 30 Hz stream) is a jump (a restarted or a lying publisher),
/// counted as ReceiverStats::seq_jumps, not as that many lost messages.
inline constexpr std::uint64_t kMaxSequenceGap = 18000;

class MessageReceiver {
 public:
  /// subscriber may be null: then only accept() is of use (replay).
  explicit MessageReceiver(Subscriber* subscriber, const CodecOptions& options = {});
  /// The next valid message within timeout_ms; bad ones are counted and skipped.
  std::optional<Incoming> receive(int timeout_ms);
  /// Checks one raw message (used by receive and by the replayer).
  std::optional<Incoming> accept(Received raw);
  /// Called with every raw message before it is decoded (the recorder).
  void set_tap(std::function<void(const Received&)> tap) { tap_ = std::move(tap); }
  const ReceiverStats& stats() const { return stats_; }
  /// true: accept() leaves the sequence state alone; the caller calls note_sequence() for the messages
  /// that passed its own checks, so that a forged message cannot move `lost` / `restarts`.
  void defer_sequences(bool deferred) { defer_sequences_ = deferred; }
  void note_sequence(const std::string& topic, std::uint64_t seq);

 private:
  bool defer_sequences_ = false;
  Subscriber* subscriber_;
  CodecOptions options_;
  std::function<void(const Received&)> tap_;
  std::map<std::string, std::uint64_t> last_seq_;
  ReceiverStats stats_;
};

}  // namespace edgescene::net
