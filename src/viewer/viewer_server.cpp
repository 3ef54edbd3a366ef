#include "viewer/viewer_server.hpp"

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

// `rel` under `root`, refusing paths that climb out of it.
std::optional<fs::path> under(const fs::path& root, const std::string& rel) {
  if (rel.find("..") != std::string::npos) return std::nullopt;
  fs::path p = root / rel;
  if (!fs::is_regular_file(p)) return std::nullopt;
  return p;
}

}  // namespace

struct ViewerServer::Impl {
  ViewerOptions options;
  fs::path web, three;
  WsServer server;
  std::thread io;
  std::mutex mutex;  // guards clients and greeting
  std::set<Hdl, std::owner_less<Hdl>> clients;
  std::function<std::vector<std::string>()> greeting;
  std::atomic<int> port{0};
  bool running = false;

  void on_http(Hdl h) {
    auto con = server.get_con_from_hdl(h);
    std::string path = con->get_resource();
    if (auto q = path.find('?'); q != std::string::npos) path.resize(q);
    std::optional<fs::path> file;
    if (path == "/" || path == "/index.html") file = under(web, "index.html");
    else if (path.rfind("/three/", 0) == 0) file = under(three / "build", path.substr(7));
    else if (path.rfind("/addons/", 0) == 0) file = under(three / "examples" / "jsm", path.substr(8));
    else file = under(web, path.substr(1));
    std::optional<std::string> body = file ? read_file(*file) : std::nullopt;
    if (!body) {
      con->set_status(websocketpp::http::status_code::not_found);
      con->set_body("not found: " + path + "\n");
      return;
    }
    con->set_status(websocketpp::http::status_code::ok);
    con->append_header("Content-Type", mime(*file));
    con->append_header("Cache-Control", "no-cache");
    con->set_body(std::move(*body));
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
};

ViewerServer::ViewerServer(const ViewerOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  const fs::path src = EDGESCENE_SOURCE_DIR;
  impl_->web = options.web_root.empty() ? src / "web" : fs::path(options.web_root);
  impl_->three = options.three_root.empty() ? src / "third_party" / "three" / "package" : fs::path(options.three_root);
}

ViewerServer::~ViewerServer() { stop(); }

void ViewerServer::start() {
  Impl& d = *impl_;
  if (d.running) return;
  d.server.clear_access_channels(websocketpp::log::alevel::all);
  d.server.clear_error_channels(websocketpp::log::elevel::all);
  d.server.init_asio();
  d.server.set_reuse_addr(true);
  d.server.set_http_handler([&d](Hdl h) { d.on_http(h); });
  d.server.set_open_handler([&d](Hdl h) { d.on_open(h); });
  d.server.set_close_handler([&d](Hdl h) { d.on_close(h); });
  d.server.set_fail_handler([&d](Hdl h) { d.on_close(h); });
  websocketpp::lib::error_code ec;
  asio::ip::tcp::endpoint ep(asio::ip::make_address(d.options.bind), static_cast<unsigned short>(d.options.port));
  d.server.listen(ep, ec);
  if (ec) throw std::runtime_error("viewer: cannot listen on port " + std::to_string(d.options.port) + ": " + ec.message());
  d.server.start_accept(ec);
  if (ec) throw std::runtime_error("viewer: accept failed: " + ec.message());
  asio::error_code aec;
  d.port = d.server.get_local_endpoint(aec).port();
  d.running = true;
  d.io = std::thread([&d] { d.server.run(); });
}

void ViewerServer::stop() {
  Impl& d = *impl_;
  if (!d.running) return;
  d.running = false;
  websocketpp::lib::error_code ec;
  d.server.stop_listening(ec);
  {
    std::lock_guard lock(d.mutex);
    for (const auto& h : d.clients) d.server.close(h, websocketpp::close::status::going_away, "bye", ec);
  }
  d.server.stop();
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
