#pragma once
// Why decode() refused a message: a small closed set of reasons, so that a receiver can count
// rejections by reason (a summary line per reason), plus a one-line detail for logs. Neither the
// reason nor the detail ever holds bytes from the wire (a rejected camera id is not echoed).
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace edgescene::net {

enum class DecodeReason : std::uint8_t {
  kTooShort,       ///< shorter than a FlatBuffer header
  kNotEdgescene,   ///< wrong file identifier
  kMalformed,      ///< the FlatBuffers verifier refused the buffer (offsets, sizes, alignment)
  kNoBody,         ///< no body, or a body type this build does not know
  kIdTooLong,      ///< a camera / sensor id longer than CodecOptions::max_id_bytes
  kIdInvalidUtf8,  ///< a camera / sensor id that is not valid UTF-8
  kIdControlChar,  ///< a camera / sensor id with a control character (C0, DEL, C1)
  kNonFinite,      ///< a number that is (or decodes to) NaN or ±inf
  kInconsistent,   ///< contents that break the core types' invariants (counts, sizes, indices, flags)
};
inline constexpr std::size_t kNumDecodeReasons = 9;

/// Stable snake_case name of a reason ("id_invalid_utf8"), for summaries, status JSON and metrics.
std::string_view to_string(DecodeReason reason);
/// Every reason in declaration order (for tables of counters).
const std::array<DecodeReason, kNumDecodeReasons>& all_decode_reasons();

struct DecodeError {
  DecodeReason reason = DecodeReason::kMalformed;
  std::string detail;  ///< one line, e.g. "SemanticCloud: non-finite point (scale × int16 overflows)"
  std::string_view name() const { return to_string(reason); }
};

}  // namespace edgescene::net
