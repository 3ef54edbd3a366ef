#include "viewer/foxglove_server.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include "viewer/request_guard.hpp"

namespace edgescene::viewer {

using WsServer = websocketpp::server<websocketpp::config::asio>;
using Hdl = websocketpp::connection_hdl;

namespace {

constexpr const char* kSubprotocol = "foxglove.websocket.v1";
constexpr std::uint8_t kMessageData = 0x01;  // server binary opcode (spec: "Message Data")

struct Channel {
  std::uint32_t id = 0;
  std::string topic, schema_name, schema_text;
  bool latched = false;
};

// messageData with the subscription id left 0 (bytes 1..4, set per subscription).
std::string message_frame(std::uint64_t log_time, const std::vector<std::uint8_t>& cdr) {
  std::string frame(1 + 4 + 8 + cdr.size(), '\0');
  frame[0] = static_cast<char>(kMessageData);
  for (int i = 0; i < 8; ++i) frame[5 + i] = static_cast<char>((log_time >> (8 * i)) & 0xff);
  if (!cdr.empty()) std::memcpy(frame.data() + 13, cdr.data(), cdr.size());
  return frame;
}

struct ClientState {
  std::map<std::uint32_t, std::uint32_t> subscriptions;  // subscription id → channel id
  std::uint32_t advertised_upto = 0;                     // channel ids are given in increasing order
};

nlohmann::json channel_json(const Channel& c) {
  return {{"id", c.id},
          {"topic", c.topic},
          {"encoding", "cdr"},
          {"schemaName", c.schema_name},
          {"schema", c.schema_text},
          {"schemaEncoding", "ros2msg"}};
}

}  // namespace

struct FoxgloveServer::Impl {
  FoxgloveOptions options;
  WsServer server;
  std::thread io;
  ViewerAccess access;
  std::string session_id;
  std::atomic<int> port{0}, clients{0};
  std::atomic<bool> started{false}, running{false};
  std::atomic<std::size_t> pending{0};
  std::atomic<long> sent{0}, sent_latched{0}, dropped_slow{0}, dropped_backlog{0}, bad_requests{0};
  mutable std::mutex channels_mutex;  // publish() callers and the I/O thread
  std::map<std::string, Channel> channels;
  std::uint32_t next_channel = 1;
  std::map<Hdl, ClientState, std::owner_less<Hdl>> states;  // I/O thread only
  // Kept on the I/O thread after delivery, so what a new subscription gets first is never newer than
  // what follows it.
  std::map<std::uint32_t, std::string> last_latched;  // channel id → its last messageData frame; I/O thread only

  void send_text(Hdl h, const nlohmann::json& j) {
    websocketpp::lib::error_code ec;
    server.send(h, j.dump(), websocketpp::frame::opcode::text, ec);
  }
  void status(Hdl h, int level, const std::string& message) {
    send_text(h, {{"op", "status"}, {"level", level}, {"message", message}});
  }

  // A browser page may connect only from this server's own origin or Foxglove's web app (which connects
  // from its own origin by design); clients without an Origin are not browsers.
  bool origin_allowed(const std::string& origin, const std::string& host) const {
    if (origin.empty() || access.origin_ok(origin, host)) return true;
    return std::find(options.allowed_origins.begin(), options.allowed_origins.end(), origin) !=
           options.allowed_origins.end();
  }

  // The upgrade: the token when one is set (else a Host naming this server and an allowed Origin), and
  // the subprotocol.
  bool on_validate(Hdl h) {
    auto con = server.get_con_from_hdl(h);
    const std::string host = con->get_request_header("Host");
    const bool ok = access.token.empty()
                        ? access.host_ok(host) && origin_allowed(con->get_request_header("Origin"), host)
                        : access.token_ok(con->get_resource(), con->get_request_header("Authorization"), "");
    if (!ok) {
      con->set_status(access.token.empty() ? websocketpp::http::status_code::forbidden
                                           : websocketpp::http::status_code::unauthorized);
      return false;
    }
    for (const std::string& p : con->get_requested_subprotocols())
      if (p == kSubprotocol) {
        con->select_subprotocol(kSubprotocol);
        return true;
      }
    con->set_status(websocketpp::http::status_code::bad_request);
    return false;
  }

  void on_open(Hdl h) {
    ClientState& st = states[h];
    clients = static_cast<int>(states.size());
    send_text(h, {{"op", "serverInfo"},
                  {"name", options.name},
                  {"capabilities", nlohmann::json::array()},
                  {"supportedEncodings", {"cdr"}},
                  {"metadata", nlohmann::json::object()},
                  {"sessionId", session_id}});
    nlohmann::json list = nlohmann::json::array();
    {
      std::lock_guard lock(channels_mutex);
      for (const auto& [topic, c] : channels) {
        list.push_back(channel_json(c));
        st.advertised_upto = std::max(st.advertised_upto, c.id);
      }
    }
    if (!list.empty()) send_text(h, {{"op", "advertise"}, {"channels", list}});
  }

  void on_close(Hdl h) {
    states.erase(h);
    clients = static_cast<int>(states.size());
  }

  void on_request(Hdl h, const nlohmann::json& j) {
    ClientState& st = states[h];
    const std::string op = j.value("op", "");
    if (op == "subscribe") {
      for (const auto& s : j.at("subscriptions")) {
        const auto id = s.at("id").get<std::uint32_t>();
        const auto channel = s.at("channelId").get<std::uint32_t>();
        if (channel == 0 || channel > st.advertised_upto) {
          ++bad_requests;
          status(h, 2, "subscribe: no channel " + std::to_string(channel));
          continue;
        }
        st.subscriptions[id] = channel;
        const auto last = last_latched.find(channel);
        if (last != last_latched.end() && send_message(h, id, last->second)) ++sent_latched;
      }
    } else if (op == "unsubscribe") {
      for (const auto& id : j.at("subscriptionIds")) st.subscriptions.erase(id.get<std::uint32_t>());
    } else {
      ++bad_requests;
      status(h, 1, "unsupported op '" + op + "' (capabilities are [])");
    }
  }

  void on_message(Hdl h, WsServer::message_ptr msg) {
    if (msg->get_opcode() != websocketpp::frame::opcode::text) {
      ++bad_requests;  // client binary frames need the clientPublish capability
      return status(h, 1, "binary client messages are not supported");
    }
    try {
      on_request(h, nlohmann::json::parse(msg->get_payload()));
    } catch (const std::exception& e) {  // a handler that throws would end the I/O thread
      ++bad_requests;
      status(h, 2, std::string("bad request: ") + e.what());
    }
  }

  void advertise(const Channel& c) {  // I/O thread
    const nlohmann::json msg = {{"op", "advertise"}, {"channels", {channel_json(c)}}};
    for (auto& [h, st] : states)
      if (st.advertised_upto < c.id) {
        st.advertised_upto = c.id;
        send_text(h, msg);
      }
  }

  // One messageData frame to subscription `sub` of client h, unless over its buffer bound (dropped and
  // counted). False when not sent.
  bool send_message(Hdl h, std::uint32_t sub, std::string frame) {
    websocketpp::lib::error_code ec;
    auto con = server.get_con_from_hdl(h, ec);
    if (ec) return false;
    if (con->get_buffered_amount() > options.max_buffered_bytes) {
      ++dropped_slow;
      return false;
    }
    for (int i = 0; i < 4; ++i) frame[1 + i] = static_cast<char>((sub >> (8 * i)) & 0xff);
    con->send(frame.data(), frame.size(), websocketpp::frame::opcode::binary);
    ++sent;
    return true;
  }

  // I/O thread; returns the frame (a latched channel keeps it for later subscriptions).
  std::string deliver(std::uint32_t channel, std::uint64_t log_time, const std::vector<std::uint8_t>& cdr) {
    std::string frame = message_frame(log_time, cdr);
    for (auto& [h, st] : states)
      for (const auto& [sub, ch] : st.subscriptions)
        if (ch == channel) send_message(h, sub, frame);
    return frame;
  }

  void shutdown() {  // I/O thread
    websocketpp::lib::error_code ec;
    server.stop_listening(ec);
    for (const auto& [h, st] : states) server.close(h, websocketpp::close::status::going_away, "bye", ec);
    states.clear();  // the close handlers may not run once the loop stops
    clients = 0;
    server.stop();
  }
};

FoxgloveServer::FoxgloveServer(const FoxgloveOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
}

FoxgloveServer::~FoxgloveServer() { stop(); }

void FoxgloveServer::start() {
  Impl& d = *impl_;
  if (d.started.exchange(true)) return;
  const FoxgloveOptions& o = d.options;
  if (!o.token.empty() && !valid_token(o.token))
    throw std::runtime_error("foxglove: --viewer-token may hold only A-Z a-z 0-9 - . _ ~ (1 to 256 characters)");
  if (o.port < 0 || o.port > 65535)
    throw std::runtime_error("foxglove: --foxglove-port " + std::to_string(o.port) + " is not a port (0 to 65535)");
  asio::error_code aec;
  const asio::ip::address address = asio::ip::make_address(o.bind, aec);
  if (aec) throw std::runtime_error("foxglove: --bind " + o.bind + " is not a numeric IPv4 or IPv6 address");
  if (!is_loopback_address(o.bind) && o.token.empty())
    throw std::runtime_error("foxglove: --bind " + o.bind +
                             " is not loopback: set --viewer-token T as well (connect to ws://HOST:P/?token=T)");
  d.session_id = std::to_string(std::chrono::system_clock::now().time_since_epoch().count());
  d.server.clear_access_channels(websocketpp::log::alevel::all);
  d.server.clear_error_channels(websocketpp::log::elevel::all);
  d.server.init_asio();
  d.server.set_reuse_addr(true);
  d.server.set_validate_handler([&d](Hdl h) { return d.on_validate(h); });
  d.server.set_open_handler([&d](Hdl h) { d.on_open(h); });
  d.server.set_close_handler([&d](Hdl h) { d.on_close(h); });
  d.server.set_fail_handler([&d](Hdl h) { d.on_close(h); });
  d.server.set_message_handler([&d](Hdl h, WsServer::message_ptr m) { d.on_message(h, m); });
  websocketpp::lib::error_code ec;
  d.server.listen(asio::ip::tcp::endpoint(address, static_cast<unsigned short>(o.port)), ec);
  if (ec)
    throw std::runtime_error("foxglove: cannot listen on " + o.bind + " port " + std::to_string(o.port) + ": " +
                             ec.message());
  d.server.start_accept(ec);
  if (ec) throw std::runtime_error("foxglove: accept failed: " + ec.message());
  d.port = d.server.get_local_endpoint(aec).port();
  d.access = ViewerAccess{o.token, o.bind, d.port};
  d.running = true;
  d.io = std::thread([&d] { d.server.run(); });
}

void FoxgloveServer::stop() {
  Impl& d = *impl_;
  if (!d.running.exchange(false)) return;
  asio::post(d.server.get_io_service(), [&d] { d.shutdown(); });  // websocketpp's objects: I/O thread only
  if (d.io.joinable()) d.io.join();
}

int FoxgloveServer::port() const { return impl_->port; }

void FoxgloveServer::publish(const std::string& topic, const std::string& schema_name, const std::string& schema_text,
                             std::uint64_t log_time_ns, std::vector<std::uint8_t> cdr, bool latched) {
  Impl& d = *impl_;
  if (!d.running) return;
  std::uint32_t channel = 0;
  const Channel* added = nullptr;
  {
    std::lock_guard lock(d.channels_mutex);
    auto it = d.channels.find(topic);
    if (it == d.channels.end()) {
      it = d.channels.emplace(topic, Channel{d.next_channel++, topic, schema_name, schema_text, latched}).first;
      added = &it->second;  // entries are never erased: the pointer stays valid
    }
    channel = it->second.id;
    latched = it->second.latched;
  }
  if (added) asio::post(d.server.get_io_service(), [&d, added] { d.advertise(*added); });
  if (d.clients == 0 && !latched) return;  // nobody to send to and nothing to keep: no post
  if (d.pending.fetch_add(1) >= d.options.max_pending) {
    --d.pending;
    ++d.dropped_backlog;
    return;
  }
  asio::post(d.server.get_io_service(), [&d, channel, log_time_ns, latched, data = std::move(cdr)] {
    --d.pending;
    std::string frame = d.deliver(channel, log_time_ns, data);
    if (latched) d.last_latched[channel] = std::move(frame);
  });
}

nlohmann::json FoxgloveServer::summary() const {
  const Impl& d = *impl_;
  std::size_t n = 0;
  {
    std::lock_guard lock(d.channels_mutex);
    n = d.channels.size();
  }
  return {{"port", d.port.load()},
          {"clients", d.clients.load()},
          {"channels", n},
          {"sent", d.sent.load()},
          {"sent_latched", d.sent_latched.load()},
          {"dropped_slow_client", d.dropped_slow.load()},
          {"dropped_backlog", d.dropped_backlog.load()},
          {"bad_requests", d.bad_requests.load()}};
}

}  // namespace edgescene::viewer
