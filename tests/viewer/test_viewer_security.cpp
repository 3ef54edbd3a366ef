// The viewer's access rules through real HTTP requests and WebSocket upgrades on loopback: only files
// under the web roots, loopback by default, the token when one is set, the Origin of its own pages.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "test_data.hpp"
#include "viewer/request_guard.hpp"
#include "viewer/viewer_server.hpp"

namespace edgescene::viewer {
namespace {

namespace fs = std::filesystem;

struct Response {
  int status = 0;  // 0: no response
  std::string text;
  bool has(const std::string& s) const { return text.find(s) != std::string::npos; }
};

// One raw request on loopback; reads to EOF, or to the end of the headers for an upgrade (101 keeps the
// connection open).
Response request(int port, const std::string& raw, bool upgrade = false) {
  Response r;
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  timeval tv{5, 0};
  setsockopt(s, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) {
    send(s, raw.data(), raw.size(), MSG_NOSIGNAL);
    char buf[65536];
    for (ssize_t n; (n = recv(s, buf, sizeof buf, 0)) > 0;) {
      r.text.append(buf, static_cast<std::size_t>(n));
      if (upgrade && r.text.find("\r\n\r\n") != std::string::npos) break;
    }
  }
  close(s);
  if (r.text.rfind("HTTP/1.1 ", 0) == 0) r.status = std::atoi(r.text.c_str() + 9);
  return r;
}

Response get(int port, const std::string& path, const std::string& headers = "") {
  return request(port, "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) + "\r\n" + headers +
                           "Connection: close\r\n\r\n");
}

Response upgrade(int port, const std::string& path, const std::string& headers = "") {
  return request(port,
                 "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
                     "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                     "Sec-WebSocket-Version: 13\r\n" +
                     headers + "\r\n",
                 true);
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

// A web root and a three package in a temporary folder, with a secret file beside (not under) them.
struct Roots {
  fs::path dir = fs::temp_directory_path() / ("es_viewer_sec_" + std::to_string(getpid()));
  fs::path secret = dir / "secret.txt";
  Roots() {
    fs::remove_all(dir);
    write(dir / "web/index.html", "<title>edgescene viewer</title>");
    write(dir / "web/sub/inside.txt", "inside");
    write(dir / "three/build/three.module.js", "export {};");
    write(dir / "three/examples/jsm/controls/OrbitControls.js", "export {};");
    write(secret, "TOPSECRET");
    fs::create_symlink(secret, dir / "web/escape.txt");                    // points out of the root
    fs::create_symlink("/etc", dir / "web/etc");                           // a folder out of the root
    fs::create_symlink(dir / "web/sub/inside.txt", dir / "web/link.txt");  // stays inside: served
  }
  ~Roots() { fs::remove_all(dir); }
  ViewerOptions options() const {
    ViewerOptions o;
    o.port = 0;
    o.web_root = (dir / "web").string();
    o.three_root = (dir / "three").string();
    return o;
  }
};

TEST(ViewerSecurity, ServesOnlyFilesUnderItsRoots) {
  const Roots roots;
  ViewerServer server(roots.options());
  server.start();
  const int port = server.port();
  EXPECT_EQ(get(port, "/").status, 200);
  EXPECT_EQ(get(port, "/sub/inside.txt").status, 200);
  EXPECT_EQ(get(port, "/link.txt").status, 200) << "a symlink that stays inside the root is served";
  EXPECT_EQ(get(port, "/three/three.module.js").status, 200);
  EXPECT_EQ(get(port, "/addons/controls/OrbitControls.js").status, 200);

  const std::string abs = roots.secret.string();  // "/tmp/…/secret.txt"
  const std::vector<std::string> escapes = {"//etc/passwd",
                                            "/three//etc/passwd",
                                            "/addons//etc/passwd",
                                            "//proc/self/environ",
                                            "/" + abs,
                                            "/three/" + abs,
                                            "/addons/" + abs,
                                            "/../secret.txt",
                                            "/sub/../../secret.txt",
                                            "/three/../../secret.txt",
                                            "/addons/../../../secret.txt",
                                            "/%2e%2e/secret.txt",
                                            "/..%2fsecret.txt",
                                            "/sub%2f..%2f..%2fsecret.txt",
                                            "/%252e%252e/secret.txt",
                                            "/%2F%2Fetc/passwd",
                                            "/..\\secret.txt",
                                            "/sub\\..\\..\\secret.txt",
                                            "/index.html%00.js",
                                            "/escape.txt",
                                            "/etc/passwd",
                                            "/./index.html",
                                            "/sub/",
                                            "/three/",
                                            "/three",
                                            "http://127.0.0.1/etc/passwd",
                                            "/three/..",
                                            "/addons/%2e%2e/%2e%2e/%2e%2e/secret.txt"};
  for (const std::string& path : escapes) {
    const Response r = get(port, path);
    EXPECT_TRUE(r.status == 404 || r.status == 403) << path << " → " << r.status;
    EXPECT_FALSE(r.has("TOPSECRET") || r.has("root:x:0:0")) << path;
  }
  // A raw NUL in the request line: refused (the parser may answer 400 before any handler runs).
  constexpr char raw_nul[] = "GET /index.html\0/../secret.txt HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  const Response nul = request(port, std::string(raw_nul, sizeof raw_nul - 1));
  EXPECT_FALSE(nul.has("TOPSECRET"));
  EXPECT_TRUE(nul.status == 0 || (nul.status >= 400 && nul.status < 500)) << nul.status;
  EXPECT_EQ(request(port, "POST / HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n").status, 405);
  server.stop();
}

// The kernel's view of the listening socket (/proc/net/tcp), not the server's own report.
std::string listening_address(int port) {
  std::ifstream in("/proc/net/tcp");
  std::string line;
  char want[8];
  std::snprintf(want, sizeof want, ":%04X", port);
  while (std::getline(in, line)) {
    std::istringstream f(line);
    std::string slot, local, remote, state;
    f >> slot >> local >> remote >> state;
    if (state == "0A" && local.size() == 13 && local.substr(8) == want) return local.substr(0, 8);
  }
  return "";
}

TEST(ViewerSecurity, BindsLoopbackByDefaultAndRefusesAnOpenBindWithoutToken) {
  EXPECT_EQ(ViewerOptions{}.bind, "127.0.0.1");
  const Roots roots;
  ViewerServer server(roots.options());
  server.start();
  EXPECT_EQ(listening_address(server.port()), "0100007F") << "listening on 127.0.0.1 only";
  server.stop();

  for (const char* open : {"0.0.0.0", "::"}) {
    ViewerOptions o = roots.options();
    o.bind = open;
    ViewerServer s(o);
    try {
      s.start();
      ADD_FAILURE() << open << " without a token must be refused";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("--viewer-token"), std::string::npos) << e.what();
    }
  }
  ViewerOptions bad = roots.options();
  bad.bind = "localhost";  // names are not resolved: the address is what is bound
  EXPECT_THROW(ViewerServer(bad).start(), std::runtime_error);
  bad = roots.options();
  bad.port = 99999;
  EXPECT_THROW(ViewerServer(bad).start(), std::runtime_error);
  bad = roots.options();
  bad.token = "has space";
  EXPECT_THROW(ViewerServer(bad).start(), std::runtime_error);
  EXPECT_TRUE(is_loopback_address("127.0.0.1"));
  EXPECT_TRUE(is_loopback_address("127.8.9.1"));
  EXPECT_TRUE(is_loopback_address("::1"));
  EXPECT_FALSE(is_loopback_address("0.0.0.0"));
  EXPECT_FALSE(is_loopback_address("::"));
  EXPECT_FALSE(is_loopback_address("10.0.0.1"));
}

TEST(ViewerSecurity, CliRefusesAnOpenBindWithoutTokenInOneLine) {
  const std::string listen = " --listen tcp://127.0.0.1:" + std::to_string(17000 + getpid() % 900) + " --duration 1";
  const test::CliResult open = test::run_cli("backend --rig sim:2 --bind 0.0.0.0" + listen);
  EXPECT_NE(open.rc, 0);
  EXPECT_NE(open.err.find("--bind 0.0.0.0 is not loopback: set --viewer-token"), std::string::npos) << open.err;
  EXPECT_EQ(std::count(open.err.begin(), open.err.end(), '\n'), 1) << open.err;
  const test::CliResult name = test::run_cli("demo --cameras 2 --persons 1 --bind nohost --duration 1 --port " +
                                             std::to_string(17000 + getpid() % 900 + 2));
  EXPECT_NE(name.rc, 0);
  EXPECT_NE(name.err.find("not a numeric IPv4 or IPv6 address"), std::string::npos) << name.err;
}

TEST(ViewerSecurity, TokenIsRequiredOnPagesAndOnTheWebSocket) {
  const Roots roots;
  ViewerOptions o = roots.options();
  o.token = "s3cret-T0k.en";
  ViewerServer server(o);
  server.start();
  const int port = server.port();
  EXPECT_EQ(get(port, "/").status, 401);
  EXPECT_EQ(get(port, "/?token=wrong").status, 401);
  EXPECT_EQ(get(port, "/?token=s3cret-T0k.e").status, 401) << "a prefix is not the token";
  EXPECT_EQ(get(port, "/three/three.module.js").status, 401);
  const Response page = get(port, "/?token=s3cret-T0k.en");
  EXPECT_EQ(page.status, 200);
  EXPECT_TRUE(page.has("Set-Cookie: edgescene_token=s3cret-T0k.en")) << "module imports carry no query";
  EXPECT_EQ(get(port, "/three/three.module.js", "Cookie: a=b; edgescene_token=s3cret-T0k.en\r\n").status, 200);
  EXPECT_EQ(get(port, "/", "Authorization: Bearer s3cret-T0k.en\r\n").status, 200);
  EXPECT_EQ(get(port, "/", "Authorization: Bearer wrong\r\n").status, 401);
  EXPECT_EQ(get(port, "/../secret.txt?token=s3cret-T0k.en").status, 404);

  EXPECT_EQ(upgrade(port, "/").status, 401);
  EXPECT_EQ(upgrade(port, "/?token=nope").status, 401);
  EXPECT_EQ(upgrade(port, "/?token=s3cret-T0k.en").status, 101);
  EXPECT_EQ(upgrade(port, "/", "Authorization: Bearer s3cret-T0k.en\r\n").status, 101);
  EXPECT_EQ(upgrade(port, "/?token=s3cret-T0k.en", "Origin: http://evil.example\r\n").status, 403);
  server.stop();
}

TEST(ViewerSecurity, WebSocketOnlyFromItsOwnPagesAndHost) {
  const Roots roots;
  ViewerServer server(roots.options());
  server.start();
  const int port = server.port();
  const std::string p = std::to_string(port);
  EXPECT_EQ(upgrade(port, "/").status, 101) << "no Origin: a non-browser client";
  EXPECT_EQ(upgrade(port, "/", "Origin: http://127.0.0.1:" + p + "\r\n").status, 101);
  EXPECT_EQ(upgrade(port, "/", "Origin: http://localhost:" + p + "\r\n").status, 101);
  for (const std::string& origin : std::vector<std::string>{
           "http://evil.example", "http://evil.example:" + p, "http://127.0.0.1:" + p + ".evil.example",
           "https://127.0.0.1:1", "null", "http://localhost.evil.example:" + p})
    EXPECT_EQ(upgrade(port, "/", "Origin: " + origin + "\r\n").status, 403) << origin;
  // A page fetched through a name that resolves to 127.0.0.1 (DNS rebinding) is refused without a token.
  const Response rebound = request(port, "GET / HTTP/1.1\r\nHost: evil.example:" + p + "\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(rebound.status, 403);
  EXPECT_EQ(request(port, "GET / HTTP/1.1\r\nHost: localhost:" + p + "\r\nConnection: close\r\n\r\n").status, 200);
  server.stop();
}

TEST(ViewerSecurity, AccessRulesOnTheirOwn) {
  const ViewerAccess a{"", "127.0.0.1", 8080};
  EXPECT_TRUE(a.host_ok("127.0.0.1:8080"));
  EXPECT_TRUE(a.host_ok("LOCALHOST"));
  EXPECT_FALSE(a.host_ok("127.0.0.1:8081"));
  EXPECT_FALSE(a.host_ok("evil.example:8080"));
  EXPECT_TRUE(a.origin_ok("", "anything"));
  EXPECT_FALSE(a.origin_ok("http://evil.example:8080", "evil.example:8080")) << "no token: Host is no proof";
  const ViewerAccess t{"tok", "0.0.0.0", 8080};
  EXPECT_TRUE(t.origin_ok("http://viewer-host:8080", "viewer-host:8080")) << "token set: the page's own host";
  EXPECT_FALSE(t.origin_ok("http://evil.example", "viewer-host:8080"));
  EXPECT_TRUE(t.token_ok("/?a=1&token=tok", "", ""));
  EXPECT_FALSE(t.token_ok("/?token=tok2", "", ""));
  EXPECT_TRUE(t.token_ok("/", "bearer tok", ""));
  EXPECT_EQ(query_value("/p?x=1&token=abc&y", "token"), "abc");
  EXPECT_EQ(cookie_value("a=1; edgescene_token=z", "edgescene_token"), "z");
  const fs::path root = fs::temp_directory_path();
  EXPECT_FALSE(resolve_under(root, "").has_value());
  EXPECT_FALSE(resolve_under(root, "a//b").has_value());
  EXPECT_FALSE(resolve_under(root, "a/./b").has_value());
}

}  // namespace
}  // namespace edgescene::viewer
