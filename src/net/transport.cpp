#include "net/transport.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zmq.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <zmq.hpp>

#include "net/wire_text.hpp"

namespace edgescene::net {

namespace {
std::string mode_text(mode_t m) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04o", static_cast<unsigned>(m & 07777));
  return buf;
}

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
    if (bind)
      s.bind(endpoint);
    else
      s.connect(endpoint);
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
  // One descriptor for the permission check and the read: the file checked is the file read.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error("cannot read key file " + path + ": " + std::strerror(errno));
  struct stat st {};
  std::string text;
  char buf[512];
  ssize_t n = 0;
  const bool stat_ok = ::fstat(fd, &st) == 0;
  while (stat_ok && text.size() < 4096 && (n = ::read(fd, buf, sizeof buf)) > 0)
    text.append(buf, static_cast<std::size_t>(n));
  ::close(fd);
  if (!stat_ok || n < 0) throw std::runtime_error("cannot read key file " + path);
  std::istringstream in(text);
  CurveKeys k;
  std::getline(in, k.public_key);
  std::getline(in, k.secret_key);
  if (k.public_key.size() != 40 || (!k.secret_key.empty() && k.secret_key.size() != 40))
    throw std::runtime_error(path + ": not a Z85 CURVE key file (40-character public, then secret line)");
  // A secret anyone else on the machine can read defeats CURVE (ssh refuses such keys for the same reason).
  if (!k.secret_key.empty() && (st.st_mode & (S_IRWXG | S_IRWXO)) != 0)
    throw std::runtime_error(path + ": secret key file is accessible by group or others (mode " +
                             mode_text(st.st_mode) + "); run chmod 600 " + path);
  return k;
}

void save_curve_keys(const CurveKeys& keys, const std::string& path) {
  // Created 0600 from the start (a chmod afterwards leaves a window) under a temporary name, then renamed
  // over `path`: an existing file's mode is never inherited and a reader never sees half a key.
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0600);
  if (fd < 0) throw std::runtime_error("cannot write key file " + path + ": " + std::strerror(errno));
  const std::string text = keys.public_key + "\n" + keys.secret_key + "\n";
  const bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()) && ::fsync(fd) == 0;
  ::close(fd);
  if (!ok || ::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw std::runtime_error("cannot write key file " + path + ": " + std::strerror(err));
  }
}

std::vector<AuthorisedKey> read_authorised_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read authorised keys file " + path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) {
    while (!l.empty() && (l.back() == '\r' || l.back() == ' ' || l.back() == '\t')) l.pop_back();
    lines.push_back(l);
  }
  // keygen's key file: public line, then the secret line that belongs to it (checked, so that a list of
  // two bare public keys is not mistaken for one).
  if (lines.size() == 2 && lines[0].size() == 40 && lines[1].size() == 40) {
    char derived[41];
    if (zmq_curve_public(derived, lines[1].c_str()) == 0 && lines[0] == derived) return {{lines[0], {}}};
  }
  std::vector<AuthorisedKey> keys;
  for (std::size_t n = 0; n < lines.size(); ++n) {
    const std::string& l = lines[n];
    const auto start = l.find_first_not_of(" \t");
    if (start == std::string::npos || l[start] == '#') continue;
    const auto space = l.find_first_of(" \t", start);
    AuthorisedKey k{l.substr(start, space == std::string::npos ? std::string::npos : space - start), {}};
    std::uint8_t raw[32];
    if (k.public_key.size() != 40 || !zmq_z85_decode(raw, k.public_key.c_str()))
      throw std::runtime_error(path + ":" + std::to_string(n + 1) +
                               ": expected a 40-character Z85 public key, then optionally id1,id2,...");
    if (space != std::string::npos) {
      std::string ids = l.substr(l.find_first_not_of(" \t", space));
      for (std::size_t a = 0; a <= ids.size();) {
        const std::size_t b = std::min(ids.find(',', a), ids.size());
        if (b > a) k.camera_ids.push_back(ids.substr(a, b - a));
        a = b + 1;
      }
      if (k.camera_ids.empty() || ids.find_first_of(" \t") != std::string::npos)
        throw std::runtime_error(path + ":" + std::to_string(n + 1) +
                                 ": camera ids must be one comma-separated list without spaces");
    }
    keys.push_back(std::move(k));
  }
  if (keys.empty()) throw std::runtime_error(path + ": no public key in the authorised keys file");
  return keys;
}

// ---- Context with the ZAP handler ----------------------------------------------------------------

struct Context::Impl {
  zmq::context_t ctx{1};
  std::thread zap;
  std::atomic<bool> stop{false};
  std::atomic<long> accepted{0}, refused{0};
  std::set<std::string> keys;           // Z85 public keys
  std::set<std::string> refused_peers;  // addresses already logged (the handler thread only)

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
      std::string key;
      if (req.size() >= 7 && req[5].to_string() == "CURVE" && req[6].size() == 32) {
        char z85[41];
        zmq_z85_encode(z85, static_cast<const std::uint8_t*>(req[6].data()), 32);
        key = z85;
        ok = keys.count(key) > 0;
      }
      (ok ? accepted : refused)++;
      // Once per peer address (a refused sensor retries every reconnect interval): say who was refused.
      const std::string address = req.size() > 3 ? req[3].to_string() : "";
      if (!ok && refused_peers.size() < 1024 && refused_peers.insert(address).second)
        std::cerr << "backend: refused a CURVE connection from " << escaped(address) << " (key "
                  << (key.empty() ? std::string("none") : key) << " is not authorised); counted as curve_refused\n";
      const std::string version = req.empty() ? "1.0" : req[0].to_string();
      const std::string id = req.size() > 1 ? req[1].to_string() : "";
      rep.send(zmq::buffer(version), zmq::send_flags::sndmore);
      rep.send(zmq::buffer(id), zmq::send_flags::sndmore);
      rep.send(zmq::str_buffer(ok ? "200" : "400"), zmq::send_flags::sndmore);
      rep.send(zmq::buffer(std::string(ok ? "OK" : "unauthorised key")), zmq::send_flags::sndmore);
      rep.send(zmq::buffer(ok ? key : std::string()), zmq::send_flags::sndmore);  // user id: User-Id of its messages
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
      Received r{frames[0].to_string(), std::vector<std::uint8_t>(p, p + frames[1].size()), {}};
      if (const char* user = zmq_msg_gets(frames[1].handle(), "User-Id")) r.user_id = user;
      return r;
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
  const bool digits =
      !p.empty() && p.size() <= 5 && std::all_of(p.begin(), p.end(), [](char c) { return c >= '0' && c <= '9'; });
  const int port = digits ? std::stoi(p) : -1;
  if (port < 1 || port > 65535) throw std::invalid_argument("endpoint '" + endpoint + "': port must be 1..65535");
  return port;
}

std::string next_port(const std::string& endpoint) {
  const int port = endpoint_port(endpoint);
  if (port == 65535)
    throw std::invalid_argument("endpoint '" + endpoint + "': port must be below 65535 (outputs go on port + 1)");
  return endpoint.substr(0, endpoint.rfind(':') + 1) + std::to_string(port + 1);
}

std::string connectable(const std::string& endpoint) {
  std::string e = endpoint;
  for (const char* any : {"tcp://*:", "tcp://0.0.0.0:"})
    if (e.rfind(any, 0) == 0) e = "tcp://127.0.0.1:" + e.substr(std::string(any).size());
  return e;
}

}  // namespace edgescene::net
