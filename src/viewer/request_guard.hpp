#pragma once
// What a request to the viewer must satisfy before it is served (viewer_server.cpp applies it): its path
// names a regular file under a web root after normalisation, it carries the token when one is set, and
// its Host / Origin are the viewer's own (DNS rebinding, cross-site WebSockets). Plain C++ without
// websocketpp, so each rule is testable on its own.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace edgescene::viewer {

/// `rel` (the URL path below a root's prefix, as received) as a regular file under `root` (canonical), or
/// nothing. Refused before the file system is asked: empty, absolute and `//` forms, any `%` (encoded
/// dots and separators, double encoding: no served file needs one), NUL and control bytes, backslashes,
/// empty, `.` and `..` segments. Then the std::filesystem::weakly_canonical result must lie under `root`,
/// so a symlink that points out of it is refused too.
std::optional<std::filesystem::path> resolve_under(const std::filesystem::path& root, std::string_view rel);

/// True for a numeric loopback address (127.0.0.0/8, ::1); false for anything else, names included.
bool is_loopback_address(const std::string& address);

/// True when `token` may be used in a URL as is (1–256 characters of A–Z a–z 0–9 `-._~`).
bool valid_token(std::string_view token);

/// Who may use the viewer, for one bound server.
struct ViewerAccess {
  std::string token;  ///< required on every request when not empty
  std::string bind;   ///< the address the server listens on
  int port = 0;       ///< the port it listens on (the real one)

  /// The token check: true when no token is set, or when `?token=` in `resource`, `Authorization: Bearer`
  /// or the `edgescene_token` cookie carries it (compared in constant time).
  bool token_ok(std::string_view resource, std::string_view authorization, std::string_view cookie) const;
  /// A Host header naming this server: 127.0.0.1, localhost, [::1] or the bind address, with this port or
  /// none. Without a token this refuses pages fetched through a rebinding DNS name.
  bool host_ok(std::string_view host) const;
  /// A WebSocket Origin: missing (non-browser clients), or http://H where host_ok(H); with a token set,
  /// also the request's own Host (a browser on another machine uses the server's name, and the token
  /// already proves the page came from the operator).
  bool origin_ok(std::string_view origin, std::string_view host) const;
};

/// The value of `key` in the query of `resource` (`/path?a=1&key=v`), or empty.
std::string query_value(std::string_view resource, std::string_view key);
/// The value of cookie `name` in a Cookie header, or empty.
std::string cookie_value(std::string_view header, std::string_view name);

}  // namespace edgescene::viewer
