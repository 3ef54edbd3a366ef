#include "net/channel.hpp"

#include <chrono>
#include <stdexcept>

#include "net/wire_text.hpp"

namespace edgescene::net {

std::string poses_topic(const std::string& id) { return "poses/" + id; }
std::string cloud_topic(const std::string& id) { return "cloud/" + id; }
std::string feedback_topic(const std::string& id) { return "feedback/" + id + "/"; }

MessageSender::MessageSender(Publisher& publisher, const CodecOptions& options)
    : publisher_(publisher), options_(options) {}

bool MessageSender::send(const std::string& topic, const Body& body, Stamp now) {
  std::uint64_t& seq = seq_[topic];
  const Bytes bytes = encode(body, Header{seq, now}, options_);
  if (!publisher_.send(topic, bytes)) return false;  // not numbered: the receiver sees no gap for a refused send
  ++seq;
  last_bytes_ = topic.size() + bytes.size();
  return true;
}

bool MessageSender::send_prepared(const std::string& topic, Bytes& bytes, Stamp stamp, Stamp now,
                                  std::optional<double> feedback_delay) {
  std::uint64_t& seq = seq_[topic];
  if (!restamp(bytes, Header{seq, now}, stamp, feedback_delay))
    throw std::invalid_argument("send_prepared: not a buffer from encode_restampable");
  if (!publisher_.send(topic, bytes)) return false;
  ++seq;
  last_bytes_ = topic.size() + bytes.size();
  return true;
}

MessageReceiver::MessageReceiver(Subscriber* subscriber, const CodecOptions& options)
    : subscriber_(subscriber), options_(options) {}

std::optional<Incoming> MessageReceiver::receive(int timeout_ms) {
  if (!subscriber_) return std::nullopt;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  for (;;) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    std::optional<Received> raw = subscriber_->receive(static_cast<int>(std::max<long>(0, left.count())));
    if (!raw) return std::nullopt;
    const std::int64_t at =
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
            .count();
    if (tap_) tap_(*raw);
    if (auto in = accept(std::move(*raw))) {
      in->received_ns = at;
      return in;
    }
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
  }
}

std::optional<Incoming> MessageReceiver::accept(Received raw) {
  std::string why;
  std::optional<Message> m = decode(raw.payload, &why, options_);
  if (!m) {
    ++stats_.bad;
    stats_.last_error = escaped(raw.topic) + ": " + why;
    return std::nullopt;
  }
  if (!defer_sequences_) note_sequence(raw.topic, m->header.seq);
  ++stats_.received;
  const std::size_t bytes = raw.topic.size() + raw.payload.size();
  stats_.bytes += bytes;
  const std::int64_t now =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
  return Incoming{std::move(raw.topic), std::move(*m), bytes, now, std::move(raw.user_id)};
}

void MessageReceiver::note_sequence(const std::string& topic, std::uint64_t seq) {
  auto it = last_seq_.find(topic);
  if (it == last_seq_.end()) {
    last_seq_.emplace(topic, seq);
    return;
  }
  if (seq > it->second && seq - it->second - 1 <= kMaxSequenceGap)
    stats_.lost += static_cast<long>(seq - it->second - 1);
  else if (seq > it->second)
    ++stats_.seq_jumps;
  else
    ++stats_.restarts;
  it->second = seq;
}

}  // namespace edgescene::net
