#include "net/transport.hpp"

#include <zmq.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <fstream>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <zmq.hpp>

namespace edgescene::net {

namespace {
// zmq::poll that treats a signal (EINTR: SIGINT/SIGTERM asking the process to stop) as "nothing ready", so
// that the caller's loop sees its stop flag instead of an exception.
void poll_items(zmq::pollitem_t* items, std::size_t n, int timeout_ms) {
  try {
    zmq::poll(items, n, std::chrono::milliseconds(timeout_ms));
  } catch (const zmq::error_t& e) {
    if (e.num() != EINTR) throw;
    for (std::size_t i = 0; i < n; ++i) items[i].revents = 0;
  }
}
}  // namespace


namespace {

constexpr const char* kZapEndpoint = "inproc://zeromq.zap.01";  // fixed by the ZAP RFC (27/ZAP)

void apply(zmq::socket_t& s, const SocketOptions& o, bool publisher) {
  s.set(zmq::sockopt::linger, o.linger_ms);
  if (publisher) {
    s.set(zmq::sockopt::sndhwm, o.hwm);
    s.set(zmq::sockopt::xpub_nodrop, 1);  // at the HWM send fails (EAGAIN) instead of dropping silently
  } else {
    s.set(zmq::sockopt::rcvhwm, o.hwm);
  }
  if (o.curve) {
    const CurveOptions& c = *o.curve;
    if (c.role == CurveOptions::Role::kServer) {
      s.set(zmq::sockopt::curve_server, 1);
      s.set(zmq::sockopt::curve_secretkey, c.own.secret_key);
      s.set(zmq::sockopt::zap_domain, "edgescene");
    } else {
      s.set(zmq::sockopt::curve_serverkey, c.server_public_key);
      s.set(zmq::sockopt::curve_publickey, c.own.public_key);
      s.set(zmq::sockopt::curve_secretkey, c.own.secret_key);
    }
  }
}

void open(zmq::socket_t& s, const std::string& endpoint, bool bind) {
  try {
    if (bind) s.bind(endpoint);
    else s.connect(endpoint);
  } catch (const zmq::error_t& e) {
    throw std::runtime_error(std::string(bind ? "cannot bind " : "cannot connect ") + endpoint + ": " + e.what());
  }
}

}  // namespace

CurveKeys make_curve_keys() {
  char pub[41], sec[41];
  if (zmq_curve_keypair(pub, sec) != 0) throw std::runtime_error("libzmq has no CURVE support");
  return {pub, sec};
}

CurveKeys load_curve_keys(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read key file " + path);
  CurveKeys k;
  std::getline(in, k.public_key);
  std::getline(in, k.secret_key);
  if (k.public_key.size() != 40 || (!k.secret_key.empty() && k.secret_key.size() != 40))
    throw std::runtime_error(path + ": not a Z85 CURVE key file (40-character public, then secret line)");
  return k;
}

void save_curve_keys(const CurveKeys& keys, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write key file " + path);
  out << keys.public_key << '\n' << keys.secret_key << '\n';
}

// ---- Context with the ZAP handler ----------------------------------------------------------------

struct Context::Impl {
  zmq::context_t ctx{1};
  std::thread zap;
  std::atomic<bool> stop{false};
  std::atomic<long> accepted{0}, refused{0};
  std::set<std::string> keys;  // Z85 public keys

  // 27/ZAP: request = version, request id, domain, address, identity, mechanism, credentials…;
  // reply = version, request id, status code, status text, user id, metadata.
  void serve(zmq::socket_t rep) {
    while (!stop) {
      zmq::pollitem_t item{rep.handle(), 0, ZMQ_POLLIN, 0};
      poll_items(&item, 1, 50);
      if (!(item.revents & ZMQ_POLLIN)) continue;
      std::vector<zmq::message_t> req;
      do {
        zmq::message_t m;
        if (!rep.recv(m)) break;
        req.push_back(std::move(m));
      } while (rep.get(zmq::sockopt::rcvmore));
      bool ok = false;
      if (req.size() >= 7 && req[5].to_string() == "CURVE" && req[6].size() == 32) {
        char z85[41];
        zmq_z85_encode(z85, static_cast<const std::uint8_t*>(req[6].data()), 32);
        ok = keys.count(z85) > 0;
      }
      (ok ? accepted : refused)++;
      const std::string version = req.empty() ? "1.0" : req[0].to_string();
      const std::string id = req.size() > 1 ? req[1].to_string() : "";
      rep.send(zmq::buffer(version), zmq::send_flags::sndmore);
      rep.send(zmq::buffer(id), zmq::send_flags::sndmore);
      rep.send(zmq::str_buffer(ok ? "200" : "400"), zmq::send_flags::sndmore);
      rep.send(zmq::buffer(std::string(ok ? "OK" : "unauthorised key")), zmq::send_flags::sndmore);
      rep.send(zmq::str_buffer(""), zmq::send_flags::sndmore);
      rep.send(zmq::str_buffer(""), zmq::send_flags::none);
    }
  }
};

Context::Context() : impl_(std::make_unique<Impl>()) {}
Context::~Context() {
  impl_->stop = true;
  if (impl_->zap.joinable()) impl_->zap.join();
}

void Context::authorise(std::vector<std::string> client_public_keys) {
  if (impl_->zap.joinable()) throw std::logic_error("Context::authorise called twice");
  impl_->keys = {client_public_keys.begin(), client_public_keys.end()};
  // Bound here, before any CURVE server socket exists, then handed to the handler thread (a socket may
  // move between threads across a full barrier such as the thread start).
  zmq::socket_t rep(impl_->ctx, zmq::socket_type::rep);
  rep.set(zmq::sockopt::linger, 0);
  rep.bind(kZapEndpoint);
  impl_->zap = std::thread([this, r = std::move(rep)]() mutable { impl_->serve(std::move(r)); });
}

long Context::zap_accepted() const { return impl_->accepted; }
long Context::zap_refused() const { return impl_->refused; }
void* Context::raw() { return &impl_->ctx; }

// ---- Publisher / Subscriber ---------------------------------------------------------------------

namespace {
zmq::context_t& ctx_of(Context& c) { return *static_cast<zmq::context_t*>(c.raw()); }
}  // namespace

struct Publisher::Impl {
  zmq::socket_t socket;
};

Publisher::Publisher(Context& context, const std::string& endpoint, bool bind, const SocketOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->socket = zmq::socket_t(ctx_of(context), zmq::socket_type::pub);
  apply(impl_->socket, options, true);
  open(impl_->socket, endpoint, bind);
}
Publisher::~Publisher() = default;
Publisher::Publisher(Publisher&&) noexcept = default;

bool Publisher::send(std::string_view topic, std::span<const std::uint8_t> payload) {
  zmq::socket_t& s = impl_->socket;
  // Both frames go out or neither: with nodrop, a full queue refuses the first frame.
  auto r = s.send(zmq::buffer(topic.data(), topic.size()), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
  if (!r) {
    ++dropped_;
    return false;
  }
  s.send(zmq::buffer(payload.data(), payload.size()), zmq::send_flags::none);
  ++sent_;
  bytes_ += topic.size() + payload.size();
  return true;
}

struct Subscriber::Impl {
  zmq::socket_t socket;
};

Subscriber::Subscriber(Context& context, const std::string& endpoint, bool bind, const SocketOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->socket = zmq::socket_t(ctx_of(context), zmq::socket_type::sub);
  apply(impl_->socket, options, false);
  open(impl_->socket, endpoint, bind);
}
Subscriber::~Subscriber() = default;
Subscriber::Subscriber(Subscriber&&) noexcept = default;

void Subscriber::subscribe(const std::string& prefix) { impl_->socket.set(zmq::sockopt::subscribe, prefix); }

std::optional<Received> Subscriber::receive(int timeout_ms) {
  zmq::socket_t& s = impl_->socket;
  for (;;) {
    zmq::pollitem_t item{s.handle(), 0, ZMQ_POLLIN, 0};
    poll_items(&item, 1, timeout_ms);
    if (!(item.revents & ZMQ_POLLIN)) return std::nullopt;
    std::vector<zmq::message_t> frames;
    do {
      zmq::message_t m;
      if (!s.recv(m, zmq::recv_flags::dontwait)) break;
      frames.push_back(std::move(m));
    } while (s.get(zmq::sockopt::rcvmore));
    if (frames.size() == 2) {
      const auto* p = static_cast<const std::uint8_t*>(frames[1].data());
      return Received{frames[0].to_string(), std::vector<std::uint8_t>(p, p + frames[1].size())};
    }
    ++malformed_;
    timeout_ms = 0;  // look for a well-formed message already queued, else report a timeout
  }
}

int Subscriber::wait_any(std::span<Subscriber* const> subscribers, int timeout_ms) {
  std::vector<zmq::pollitem_t> items;
  items.reserve(subscribers.size());
  for (Subscriber* s : subscribers) items.push_back({s->impl_->socket.handle(), 0, ZMQ_POLLIN, 0});
  poll_items(items.data(), items.size(), timeout_ms);
  for (std::size_t i = 0; i < items.size(); ++i)
    if (items[i].revents & ZMQ_POLLIN) return static_cast<int>(i);
  return -1;
}

bool Subscriber::wait_ready(std::span<Subscriber* const> subscribers, int timeout_ms, std::vector<int>& ready) {
  thread_local std::vector<zmq::pollitem_t> items;
  items.clear();
  for (Subscriber* s : subscribers) items.push_back({s->impl_->socket.handle(), 0, ZMQ_POLLIN, 0});
  poll_items(items.data(), items.size(), timeout_ms);
  ready.clear();
  for (std::size_t i = 0; i < items.size(); ++i)
    if (items[i].revents & ZMQ_POLLIN) ready.push_back(static_cast<int>(i));
  return !ready.empty();
}

int endpoint_port(const std::string& endpoint) {
  const auto colon = endpoint.rfind(':');
  if (colon == std::string::npos || endpoint.rfind("tcp://", 0) != 0 || colon < 6)
    throw std::invalid_argument("endpoint '" + endpoint + "': must be tcp://HOST:PORT");
  const std::string p = endpoint.substr(colon + 1);
  const bool digits = !p.empty() && p.size() <= 5 && std::all_of(p.begin(), p.end(), [](char c) { return c >= '0' && c <= '9'; });
  const int port = digits ? std::stoi(p) : -1;
  if (port < 1 || port > 65535) throw std::invalid_argument("endpoint '" + endpoint + "': port must be 1..65535");
  return port;
}

std::string next_port(const std::string& endpoint) {
  const int port = endpoint_port(endpoint);
  if (port == 65535) throw std::invalid_argument("endpoint '" + endpoint + "': port must be below 65535 (outputs go on port + 1)");
  return endpoint.substr(0, endpoint.rfind(':') + 1) + std::to_string(port + 1);
}

std::string connectable(const std::string& endpoint) {
  std::string e = endpoint;
  for (const char* any : {"tcp://*:", "tcp://0.0.0.0:"})
    if (e.rfind(any, 0) == 0) e = "tcp://127.0.0.1:" + e.substr(std::string(any).size());
  return e;
}

}  // namespace edgescene::net
