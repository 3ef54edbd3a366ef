#pragma once
// Message codec: core types ↔ FlatBuffers bytes (schemas/messages.fbs). Every decode runs the
// FlatBuffers verifier and then checks the contents against the core types' invariants (joint counts,
// probability block size, finite numbers); a message that fails either is rejected with the reason,
// never trusted. The generated header stays inside codec.cpp.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "backend/map/map_output.hpp"
#include "core/feedback.hpp"
#include "core/person.hpp"
#include "core/semantic_cloud.hpp"
#include "net/decode_error.hpp"

namespace edgescene::net {

using Bytes = std::vector<std::uint8_t>;

enum class MessageKind { kPoses, kCloud, kFeedback, kPersons, kMap };
const char* to_string(MessageKind kind);

using Body = std::variant<PoseView, SemanticCloud, Feedback, Persons3D, map::MapUpdate>;

struct Header {
  std::uint64_t seq = 0;  ///< per publisher and topic from 0: gaps at the receiver are lost messages
  Stamp sent = 0;         ///< sender's clock at send (ns)
};

struct Message {
  Header header;
  Body body;
  MessageKind kind() const { return static_cast<MessageKind>(body.index()); }
};

struct CodecOptions {
  double cloud_step = 0.001;  ///< m per int16 step of cloud points (1 mm ≪ the sensors' 5 cm voxel filter,
                              ///< paper §3.3); grows automatically when a point lies beyond ±32.767 m
  int cloud_top_k = 3;        ///< classes sent per point (≥ num_classes: all). 3 keeps an RGB-D sensor's cloud +
                              ///< poses under 1 % of its raw stream (measured, docs/network.md); the
                              ///< segmentation's mass beyond the third class is spread evenly
  int max_classes = 255;      ///< decode rejects clouds with more classes (the taxonomy has 16)
  /// Pose keypoints and feedback joints as the quantised records (16 B / 12 B instead of 36 B / 28 B:
  /// pixels 1/8 px, covariance float16, depth 1 mm, conf 1/255; schemas/messages.fbs). A person whose
  /// values do not fit goes as floats. false: the float records only (what recordings before them hold;
  /// decode reads both either way).
  bool quantise_joints = true;
  /// Decode rejects a camera / sensor id longer than this (bytes; the rigs use ids like "cam_07"). 64
  /// leaves room for any human-readable name while keeping an id from the wire cheap to log and key on.
  std::size_t max_id_bytes = 64;
};

/// Throws std::invalid_argument for a SemanticCloud that is not consistent() or has a non-finite point (or
/// one beyond ≈ ±1e38 m, where the int16 × scale quantisation would overflow float).
Bytes encode(const Body& body, const Header& header = {}, const CodecOptions& options = {});

/// As encode(), with every scalar stored (FlatBuffers leaves out default values), so that restamp() can
/// rewrite the header and the stamp in place: a sender that publishes prepared outputs again and again
/// (`bench latency`'s precomputed sensors) pays the encoding once, not at every send.
Bytes encode_restampable(const Body& body, const CodecOptions& options = {});
/// Rewrites the header and the body's stamp (PoseView / SemanticCloud / Persons3D / MapUpdate `stamp`,
/// Feedback `sensor_stamp`) of a buffer from encode_restampable, and a pose list's feedback_delay (s) when
/// given. False (bytes untouched) when the buffer is not 8-byte aligned, fails the verifier, or lacks one
/// of the fields.
bool restamp(std::span<std::uint8_t> bytes, const Header& header, Stamp stamp,
             std::optional<double> feedback_delay = std::nullopt);

/// The message, or nullopt with `error` set (reason for counting, detail for the log) when the bytes are
/// not a valid message. Every number of an accepted message is finite and every id passes
/// check_wire_id(); the bytes may lie at any address (a misaligned buffer is copied first).
std::optional<Message> decode(std::span<const std::uint8_t> bytes, DecodeError& error,
                              const CodecOptions& options = {});
/// As above, with only the detail (`why`) kept.
std::optional<Message> decode(std::span<const std::uint8_t> bytes, std::string* why = nullptr,
                              const CodecOptions& options = {});

/// Probability after the cloud's uint8 quantisation (what decode returns for `p` with all classes sent).
float quantised_prob(float p);
/// Bytes per cloud point on the wire (3 × int16 + top_k × (probability [+ class index])).
int cloud_bytes_per_point(int num_classes, int top_k);

}  // namespace edgescene::net
