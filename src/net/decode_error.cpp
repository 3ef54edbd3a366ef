#include "net/decode_error.hpp"

namespace edgescene::net {

std::string_view to_string(DecodeReason reason) {
  switch (reason) {
    case DecodeReason::kTooShort:
      return "too_short";
    case DecodeReason::kNotEdgescene:
      return "not_edgescene";
    case DecodeReason::kMalformed:
      return "malformed";
    case DecodeReason::kNoBody:
      return "no_body";
    case DecodeReason::kIdTooLong:
      return "id_too_long";
    case DecodeReason::kIdInvalidUtf8:
      return "id_invalid_utf8";
    case DecodeReason::kIdControlChar:
      return "id_control_char";
    case DecodeReason::kNonFinite:
      return "non_finite";
    case DecodeReason::kInconsistent:
      return "inconsistent";
  }
  return "unknown";
}

const std::array<DecodeReason, kNumDecodeReasons>& all_decode_reasons() {
  static constexpr std::array<DecodeReason, kNumDecodeReasons> kAll{
      DecodeReason::kTooShort,      DecodeReason::kNotEdgescene, DecodeReason::kMalformed,
      DecodeReason::kNoBody,        DecodeReason::kIdTooLong,    DecodeReason::kIdInvalidUtf8,
      DecodeReason::kIdControlChar, DecodeReason::kNonFinite,    DecodeReason::kInconsistent};
  return kAll;
}

}  // namespace edgescene::net
