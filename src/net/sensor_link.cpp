#include "net/sensor_link.hpp"

#include "net/backend_service.hpp"

namespace edgescene::net {

SensorLink::SensorLink(Context& context, std::string sensor_id, const SensorLinkOptions& options)
    : id_(std::move(sensor_id)), options_(options) {
  pub_ = std::make_unique<Publisher>(context, options.backend, false, options.sockets);
  sub_ = std::make_unique<Subscriber>(context, next_port(options.backend), false, options.sockets);
  sub_->subscribe(feedback_topic(id_));
  sender_ = std::make_unique<MessageSender>(*pub_, options.codec);
  receiver_ = std::make_unique<MessageReceiver>(sub_.get());
}

SensorLink::~SensorLink() = default;

bool SensorLink::send(const PoseView& view) {
  const std::int64_t now = steady_ns();
  if (!sender_->send(poses_topic(id_), view, now)) {
    ++stats_.dropped;
    return false;
  }
  sent_poses(view.stamp, now);
  return true;
}

void SensorLink::sent_poses(Stamp stamp, std::int64_t now) {
  ++stats_.poses_sent;
  stats_.pose_bytes += sender_->last_bytes();
  sent_.emplace_back(stamp, now);
  while (static_cast<int>(sent_.size()) > options_.pending) sent_.pop_front();
}

bool SensorLink::send_prepared_poses(Bytes& bytes, Stamp stamp, double feedback_delay) {
  const std::int64_t now = steady_ns();
  if (!sender_->send_prepared(poses_topic(id_), bytes, stamp, now, feedback_delay)) {
    ++stats_.dropped;
    return false;
  }
  sent_poses(stamp, now);
  return true;
}

bool SensorLink::send_prepared_cloud(Bytes& bytes, Stamp stamp) {
  if (!sender_->send_prepared(cloud_topic(id_), bytes, stamp, steady_ns())) {
    ++stats_.dropped;
    return false;
  }
  ++stats_.clouds_sent;
  stats_.cloud_bytes += sender_->last_bytes();
  return true;
}

bool SensorLink::send(const SemanticCloud& cloud) {
  if (!sender_->send(cloud_topic(id_), cloud, steady_ns())) {
    ++stats_.dropped;
    return false;
  }
  ++stats_.clouds_sent;
  stats_.cloud_bytes += sender_->last_bytes();
  return true;
}

std::optional<Feedback> SensorLink::poll_feedback(int timeout_ms) {
  std::optional<Incoming> in = receiver_->receive(timeout_ms);
  if (!in) return std::nullopt;
  auto* fb = std::get_if<Feedback>(&in->message.body);
  if (!fb || fb->camera_id != id_) return std::nullopt;
  const std::int64_t now = steady_ns();  // decoded: the feedback is usable from here
  ++stats_.feedback;
  bool matched = false;
  for (auto it = sent_.rbegin(); it != sent_.rend(); ++it)
    if (it->first == fb->sensor_stamp) {
      last_rtt_ = to_seconds(now - it->second);
      rtts_ms_.push_back(last_rtt_ * 1e3);
      loops_.push_back({fb->sensor_stamp, it->second, now});
      matched = true;
      break;
    }
  if (!matched) ++stats_.unmatched_feedback;
  return std::move(*fb);
}

}  // namespace edgescene::net
