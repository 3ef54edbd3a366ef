#pragma once
// Strings from the wire (topics, camera ids) are untrusted bytes: before they reach a log line or an
// error message, escape everything that is not printable ASCII and cut them short.
#include <string>
#include <string_view>

namespace edgescene::net {

/// `s` with every byte outside printable ASCII (and the backslash) written as \xNN, at most max_bytes of
/// input shown (then "…").
std::string escaped(std::string_view s, std::size_t max_bytes = 64);

}  // namespace edgescene::net
