// libFuzzer target for the message codec (src/net/codec.*): any bytes, as a receiver gets them off the
// wire. Per input: decode (at the buffer's aligned address and at a misaligned one: same result);
// a rejection carries a reason and a detail; an accepted message has only finite numbers and valid ids,
// survives decode → encode → decode within the wire's steps, and restamps in place once re-encoded
// with encode_restampable; restamp on the raw input stays inside the buffer. Built with
// -fsanitize=fuzzer,address,undefined by scripts/fuzz.
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "message_checks.hpp"

namespace {

using namespace edgescene;
using namespace edgescene::net;
using fuzz::require;

// The re-encoding keeps as much as the wire allows: float joint records, every class of a cloud.
CodecOptions lossless() {
  CodecOptions o;
  o.quantise_joints = false;
  o.cloud_top_k = 255;
  return o;
}

Stamp body_stamp(const Message& m) {
  switch (m.kind()) {
    case MessageKind::kPoses:
      return std::get<PoseView>(m.body).stamp;
    case MessageKind::kCloud:
      return std::get<SemanticCloud>(m.body).stamp;
    case MessageKind::kFeedback:
      return std::get<Feedback>(m.body).sensor_stamp;
    case MessageKind::kPersons:
      return std::get<Persons3D>(m.body).stamp;
    case MessageKind::kMap:
      return std::get<map::MapUpdate>(m.body).stamp;
  }
  return 0;
}

void round_trip(const Message& first) {
  Bytes again;
  try {
    again = encode(first.body, first.header, lossless());
  } catch (const std::invalid_argument&) {
    // Only a cloud at the very edge of float's range (|p| ≈ 1e38 m) is refused by encode.
    const auto* c = std::get_if<SemanticCloud>(&first.body);
    require(c != nullptr, "encode threw for a decoded non-cloud");
    float max_abs = 0;
    for (const auto& p : c->points) max_abs = std::max(max_abs, p.cwiseAbs().maxCoeff());
    require(max_abs > 1e37f, "encode threw for a decoded cloud");
    return;
  }
  DecodeError error;
  const auto second = decode(again, error);
  require(second.has_value(), "the codec's own encoding of a decoded message does not decode");
  fuzz::same_message(first, *second);

  Bytes prepared = encode_restampable(first.body, lossless());
  const Header h{first.header.seq + 1, first.header.sent ^ 0x5a5a};
  const std::optional<double> delay = first.kind() == MessageKind::kPoses ? std::optional(0.25) : std::nullopt;
  require(restamp(prepared, h, 1234567, delay), "restamp refused an encode_restampable buffer");
  const auto third = decode(prepared, error);
  require(third && third->header.seq == h.seq && third->header.sent == h.sent && body_stamp(*third) == 1234567,
          "restamped buffer does not decode with the new header and stamp");
}

// restamp on the raw bytes must stay inside them (ASan). Hostile buffers may alias fields (a stamp
// that is also a keypoint's x), so what decodes afterwards is not asserted, only that decoding is safe.
void restamp_raw(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint8_t> exact(data, data + size);  // its own heap block: ASan sees one byte past the end
  if (restamp(exact, Header{7, 8}, 9, std::nullopt)) {
    DecodeError error;
    if (const auto m = decode(exact, error)) fuzz::check_finite(*m, CodecOptions{});
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const CodecOptions options;
  DecodeError error;
  const std::span<const std::uint8_t> bytes(data, size);
  const std::optional<Message> m = decode(bytes, error, options);
  if (!m) require(!error.detail.empty() && to_string(error.reason) != "unknown", "rejection without a reason");

  // The same bytes at an address ≡ 1 (mod 8): decode copies them, the result must not change.
  std::vector<std::uint8_t> shifted(size + 1);
  if (size) std::memcpy(shifted.data() + 1, data, size);
  DecodeError shifted_error;
  const auto m2 = decode(std::span<const std::uint8_t>(shifted.data() + 1, size), shifted_error, options);
  require(m.has_value() == m2.has_value(), "decode depends on the buffer's address");
  if (!m) require(error.reason == shifted_error.reason, "the reason depends on the buffer's address");

  restamp_raw(data, size);
  if (!m) return 0;
  fuzz::check_finite(*m, options);
  fuzz::same_message(*m, *m2);
  round_trip(*m);
  return 0;
}
