#pragma once
// Checks on identifiers that arrive from the wire (camera and sensor ids): bounded length, valid
// UTF-8, no control characters. An id that passes is safe to put in a map key, a log line or a JSON
// string; one that fails is rejected at decode with the reason.
#include <cstddef>
#include <optional>
#include <string>

#include "net/decode_error.hpp"

namespace edgescene::net {

/// True when `s` is well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates, ≤ U+10FFFF).
bool valid_utf8(const std::string& s);

/// nullopt when `id` is acceptable, else the reason: longer than max_bytes, not UTF-8, or holding a
/// control character (U+0000–U+001F, U+007F, U+0080–U+009F). The empty id is acceptable (absent).
std::optional<DecodeReason> check_wire_id(const std::string& id, std::size_t max_bytes);

}  // namespace edgescene::net
