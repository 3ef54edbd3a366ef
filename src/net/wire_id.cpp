#include "net/wire_id.hpp"

#include <flatbuffers/util.h>  // FromUTF8: strict decoder (rejects overlongs, surrogates, > U+10FFFF)

namespace edgescene::net {

namespace {

// Calls f(code point) for each code point; false at the first malformed sequence. FromUTF8 may look
// at the byte after the last one, which std::string guarantees to be the terminating NUL (and a NUL
// is never a continuation byte, so it stops there).
template <class F>
bool for_each_code_point(const std::string& s, F&& f) {
  const char* p = s.c_str();
  const char* const end = p + s.size();
  while (p < end) {
    const int c = flatbuffers::FromUTF8(&p);
    if (c < 0 || p > end) return false;
    if (!f(c)) return false;
  }
  return true;
}

bool control(int c) { return c < 0x20 || (c >= 0x7f && c <= 0x9f); }

}  // namespace

bool valid_utf8(const std::string& s) {
  return for_each_code_point(s, [](int) { return true; });
}

std::optional<DecodeReason> check_wire_id(const std::string& id, std::size_t max_bytes) {
  if (id.size() > max_bytes) return DecodeReason::kIdTooLong;
  bool has_control = false;
  const bool utf8 = for_each_code_point(id, [&](int c) {
    has_control = has_control || control(c);
    return true;
  });
  if (!utf8) return DecodeReason::kIdInvalidUtf8;
  if (has_control) return DecodeReason::kIdControlChar;
  return std::nullopt;
}

}  // namespace edgescene::net
