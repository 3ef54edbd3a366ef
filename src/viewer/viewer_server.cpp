#include "viewer/viewer_server.hpp"

#include "viewer/request_guard.hpp"

#include <atomic>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

namespace edgescene::viewer {

namespace fs = std::filesystem;
using WsServer = websocketpp::server<websocketpp::config::asio>;
using Hdl = websocketpp::connection_hdl;

namespace {

constexpr std::size_t kMaxBuffered = 4u << 20;  // bytes queued per client before messages are dropped

std::string mime(const fs::path& p) {
  const std::string e = p.extension().string();
  if (e == ".html") return "text/html; charset=utf-8";
  if (e == ".js" || e == ".mjs") return "text/javascript; charset=utf-8";
  if (e == ".css") return "text/css";
  if (e == ".png") return "image/png";
  if (e == ".json") return "application/json";
  return "application/octet-stream";
}

std::optional<std::string> read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path canonical_root(const fs::path& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(p, ec);
  return ec ? p.lexically_normal() : c;
}

}  // namespace

struct ViewerServer::Impl {
  ViewerOptions options;
  fs::path web, three;           // canonical roots
  fs::path three_build, addons;  // canonical: every served file must lie under one of these
  WsServer server;
  std::thread io;
  std::mutex mutex;  // guards clients and greeting
  std::set<Hdl, std::owner_less<Hdl>> clients;
  std::function<std::vector<std::string>()> greeting;
  ViewerAccess access;  // set before the I/O thread starts, read only on it
  std::atomic<int> port{0};
  std::atomic<bool> started{false}, running{false};

  static void reply(WsServer::connection_ptr con, websocketpp::http::status_code::value code, const std::string& text) {
    con->set_status(code);
    con->append_header("Content-Type", "text/plain; charset=utf-8");
    con->set_body(text + "\n");
  }

  // The client's credentials and names: token (query, header or cookie), then Host when no token is set.
  bool admitted(WsServer::connection_ptr con) {
    if (!access.token.empty()) {
      if (access.token_ok(con->get_resource(), con->get_request_header("Authorization"),
                          con->get_request_header("Cookie")))
        return true;
      reply(con, websocketpp::http::status_code::unauthorized, "token required (?token=T or Authorization: Bearer T)");
      con->append_header("WWW-Authenticate", "Bearer");
      return false;
    }
    if (access.host_ok(con->get_request_header("Host"))) return true;
    reply(con, websocketpp::http::status_code::forbidden, "forbidden: unknown Host");
    return false;
  }

  std::optional<fs::path> file_for(std::string path) const {
    if (auto q = path.find('?'); q != std::string::npos) path.resize(q);
    if (path.empty() || path.front() != '/') return std::nullopt;
    if (path == "/" || path == "/index.html") return resolve_under(web, "index.html");
    if (path.rfind("/three/", 0) == 0) return resolve_under(three_build, path.substr(7));
    if (path.rfind("/addons/", 0) == 0) return resolve_under(addons, path.substr(8));
    return resolve_under(web, path.substr(1));
  }

  void on_http(Hdl h) {
    auto con = server.get_con_from_hdl(h);
    try {
      if (con->get_request().get_method() != "GET")
        return reply(con, websocketpp::http::status_code::method_not_allowed, "only GET");
      if (!admitted(con)) return;
      const std::optional<fs::path> file = file_for(con->get_resource());
      std::optional<std::string> body = file ? read_file(*file) : std::nullopt;
      if (!body) return reply(con, websocketpp::http::status_code::not_found, "not found");
      con->set_status(websocketpp::http::status_code::ok);
      con->append_header("Content-Type", mime(*file));
      con->append_header("Cache-Control", "no-cache");
      con->append_header("X-Content-Type-Options", "nosniff");
      // Module imports (three.js) carry no query: the cookie takes the token to them and to the WebSocket.
      if (!access.token.empty() && !query_value(con->get_resource(), "token").empty())
        con->append_header("Set-Cookie", "edgescene_token=" + access.token + "; Path=/; HttpOnly; SameSite=Strict");
      con->set_body(std::move(*body));
    } catch (const std::exception&) {  // a handler that throws would end the I/O thread (std::terminate)
      reply(con, websocketpp::http::status_code::internal_server_error, "internal error");
    }
  }

  // The WebSocket upgrade: admitted like a page, and only from this server's own pages (Origin).
  bool on_validate(Hdl h) {
    auto con = server.get_con_from_hdl(h);
    if (!admitted(con)) return false;
    if (access.origin_ok(con->get_request_header("Origin"), con->get_request_header("Host"))) return true;
    reply(con, websocketpp::http::status_code::forbidden, "forbidden: cross-origin WebSocket");
    return false;
  }

  void on_open(Hdl h) {
    std::vector<std::string> first;
    {
      std::lock_guard lock(mutex);
      clients.insert(h);
      if (greeting) first = greeting();
    }
    websocketpp::lib::error_code ec;
    for (const auto& m : first) server.send(h, m, websocketpp::frame::opcode::text, ec);
  }
  void on_close(Hdl h) {
    std::lock_guard lock(mutex);
    clients.erase(h);
  }

  void shutdown() {  // I/O thread
    websocketpp::lib::error_code ec;
    server.stop_listening(ec);
    std::vector<Hdl> open;
    {
      std::lock_guard lock(mutex);
      open.assign(clients.begin(), clients.end());
    }
    for (const auto& h : open) server.close(h, websocketpp::close::status::going_away, "bye", ec);
    server.stop();
  }
};

ViewerServer::ViewerServer(const ViewerOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  const fs::path src = EDGESCENE_SOURCE_DIR;
  impl_->web = canonical_root(options.web_root.empty() ? src / "web" : fs::path(options.web_root));
  impl_->three = canonical_root(options.three_root.empty() ? src / "third_party" / "three" / "package"
                                                           : fs::path(options.three_root));
  impl_->three_build = canonical_root(impl_->three / "build");
  impl_->addons = canonical_root(impl_->three / "examples" / "jsm");
}

ViewerServer::~ViewerServer() { stop(); }

void ViewerServer::start() {
  Impl& d = *impl_;
  if (d.started.exchange(true)) return;
  const ViewerOptions& o = d.options;
  if (!o.token.empty() && !valid_token(o.token))
    throw std::runtime_error("viewer: --viewer-token may hold only A-Z a-z 0-9 - . _ ~ (1 to 256 characters)");
  if (o.port < 0 || o.port > 65535)  // a cast would bind another port silently
    throw std::runtime_error("viewer: --viewer-port " + std::to_string(o.port) + " is not a port (0 to 65535)");
  asio::error_code aec;
  const asio::ip::address address = asio::ip::make_address(o.bind, aec);
  if (aec) throw std::runtime_error("viewer: --bind " + o.bind + " is not a numeric IPv4 or IPv6 address");
  if (!is_loopback_address(o.bind) && o.token.empty())
    throw std::runtime_error(
        "viewer: --bind " + o.bind +
        " is not loopback: set --viewer-token T as well (anyone who can reach the port would see the scene)");
  d.server.clear_access_channels(websocketpp::log::alevel::all);
  d.server.clear_error_channels(websocketpp::log::elevel::all);
  d.server.init_asio();
  d.server.set_reuse_addr(true);
  d.server.set_http_handler([&d](Hdl h) { d.on_http(h); });
  d.server.set_validate_handler([&d](Hdl h) { return d.on_validate(h); });
  d.server.set_open_handler([&d](Hdl h) { d.on_open(h); });
  d.server.set_close_handler([&d](Hdl h) { d.on_close(h); });
  d.server.set_fail_handler([&d](Hdl h) { d.on_close(h); });
  websocketpp::lib::error_code ec;
  d.server.listen(asio::ip::tcp::endpoint(address, static_cast<unsigned short>(o.port)), ec);
  if (ec)
    throw std::runtime_error("viewer: cannot listen on " + o.bind + " port " + std::to_string(o.port) + ": " +
                             ec.message());
  d.server.start_accept(ec);
  if (ec) throw std::runtime_error("viewer: accept failed: " + ec.message());
  d.port = d.server.get_local_endpoint(aec).port();
  d.access = ViewerAccess{o.token, o.bind, d.port};
  d.running = true;
  d.io = std::thread([&d] { d.server.run(); });  // everything above happens-before the thread's start
}

void ViewerServer::stop() {
  Impl& d = *impl_;
  if (!d.running.exchange(false)) return;
  // websocketpp's acceptor and connections belong to the I/O thread: closing them from here raced
  // with its async_accept (a crash under repetition); the thread closes them and then stops itself.
  asio::post(d.server.get_io_service(), [&d] { d.shutdown(); });
  if (d.io.joinable()) d.io.join();
}

int ViewerServer::port() const { return impl_->port; }

void ViewerServer::broadcast(const std::string& json) {
  Impl& d = *impl_;
  if (!d.running) return;
  // websocketpp's asio transport is not thread-safe: hand the send to the I/O thread.
  asio::post(d.server.get_io_service(), [&d, msg = json] {
    std::vector<Hdl> targets;
    {
      std::lock_guard lock(d.mutex);
      targets.assign(d.clients.begin(), d.clients.end());
    }
    for (const auto& h : targets) {
      websocketpp::lib::error_code ec;
      auto con = d.server.get_con_from_hdl(h, ec);
      if (ec || con->get_buffered_amount() > kMaxBuffered) continue;
      con->send(msg, websocketpp::frame::opcode::text);
    }
  });
}

void ViewerServer::set_greeting(std::function<std::vector<std::string>()> greeting) {
  std::lock_guard lock(impl_->mutex);
  impl_->greeting = std::move(greeting);
}

int ViewerServer::clients() const {
  std::lock_guard lock(impl_->mutex);
  return static_cast<int>(impl_->clients.size());
}

bool ViewerServer::has_three() const { return fs::exists(impl_->three / "build" / "three.module.js"); }

}  // namespace edgescene::viewer
