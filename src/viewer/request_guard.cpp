#include "viewer/request_guard.hpp"

#include <arpa/inet.h>

#include <algorithm>
#include <cctype>
#include <system_error>
#include <vector>

namespace edgescene::viewer {

namespace fs = std::filesystem;

namespace {

bool lies_under(const fs::path& root, const fs::path& p) {
  auto r = root.begin(), q = p.begin();
  for (; r != root.end(); ++r, ++q)
    if (q == p.end() || *r != *q) return false;
  return q != p.end();  // strictly below: the root itself is no file to serve
}

bool safe_relative(std::string_view rel) {
  if (rel.empty() || rel.front() == '/') return false;
  for (const char c : rel) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '%' || c == '\\' || u < 0x20 || u == 0x7f) return false;
  }
  for (std::size_t start = 0;;) {
    const std::size_t end = rel.find('/', start);
    const std::string_view seg =
        rel.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start);
    if (seg.empty() || seg == "." || seg == "..") return false;
    if (end == std::string_view::npos) return true;
    start = end + 1;
  }
}

bool equal_constant_time(std::string_view a, std::string_view b) {
  unsigned diff = a.size() == b.size() ? 0u : 1u;
  for (std::size_t i = 0; i < b.size(); ++i)
    diff |= static_cast<unsigned char>(i < a.size() ? a[i] : 0) ^ static_cast<unsigned char>(b[i]);
  return diff == 0;
}

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

}  // namespace

std::optional<fs::path> resolve_under(const fs::path& root, std::string_view rel) {
  if (!safe_relative(rel)) return std::nullopt;
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(root / fs::path(std::string(rel)), ec);
  if (ec || !lies_under(root, p) || !fs::is_regular_file(p, ec)) return std::nullopt;
  return p;
}

bool is_loopback_address(const std::string& address) {
  in_addr v4{};
  if (inet_pton(AF_INET, address.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  in6_addr v6{};
  return inet_pton(AF_INET6, address.c_str(), &v6) == 1 && IN6_IS_ADDR_LOOPBACK(&v6);
}

bool valid_token(std::string_view token) {
  if (token.empty() || token.size() > 256) return false;
  return std::all_of(token.begin(), token.end(),
                     [](unsigned char c) { return std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~'; });
}

std::string query_value(std::string_view resource, std::string_view key) {
  const std::size_t q = resource.find('?');
  if (q == std::string_view::npos) return "";
  std::string_view rest = resource.substr(q + 1);
  while (!rest.empty()) {
    const std::size_t amp = rest.find('&');
    const std::string_view pair = rest.substr(0, amp);
    if (const std::size_t eq = pair.find('='); eq != std::string_view::npos && pair.substr(0, eq) == key)
      return std::string(pair.substr(eq + 1));
    if (amp == std::string_view::npos) break;
    rest.remove_prefix(amp + 1);
  }
  return "";
}

std::string cookie_value(std::string_view header, std::string_view name) {
  while (!header.empty()) {
    const std::size_t semi = header.find(';');
    const std::string_view pair = trim(header.substr(0, semi));
    if (const std::size_t eq = pair.find('='); eq != std::string_view::npos && pair.substr(0, eq) == name)
      return std::string(pair.substr(eq + 1));
    if (semi == std::string_view::npos) break;
    header.remove_prefix(semi + 1);
  }
  return "";
}

bool ViewerAccess::token_ok(std::string_view resource, std::string_view authorization, std::string_view cookie) const {
  if (token.empty()) return true;
  const std::string_view auth = trim(authorization);
  const bool bearer = auth.size() > 7 && lower(auth.substr(0, 7)) == "bearer ";
  return equal_constant_time(query_value(resource, "token"), token) ||
         (bearer && equal_constant_time(trim(auth.substr(7)), token)) ||
         equal_constant_time(cookie_value(cookie, "edgescene_token"), token);
}

bool ViewerAccess::host_ok(std::string_view host) const {
  const std::string h = lower(trim(host));
  std::string p = ":";
  p += std::to_string(port);
  std::vector<std::string> names{"127.0.0.1", "localhost", "[::1]"};
  if (!bind.empty() && bind != "0.0.0.0" && bind != "::") {  // a wildcard bind names no host
    const bool v6 = bind.find(':') != std::string::npos;
    std::string n = v6 ? "[" : "";
    n += lower(bind);
    if (v6) n += ']';
    names.push_back(std::move(n));
  }
  return std::any_of(names.begin(), names.end(), [&](const std::string& n) { return h == n || h == n + p; });
}

bool ViewerAccess::origin_ok(std::string_view origin, std::string_view host) const {
  origin = trim(origin);
  if (origin.empty()) return true;
  constexpr std::string_view scheme = "http://";
  if (origin.size() <= scheme.size() || lower(origin.substr(0, scheme.size())) != scheme) return false;
  const std::string_view from = origin.substr(scheme.size());
  if (host_ok(from)) return true;
  return !token.empty() && !trim(host).empty() && lower(from) == lower(trim(host));
}

}  // namespace edgescene::viewer
