#include "runtime/networked_sensor_loop.hpp"

namespace edgescene::runtime {

NetworkedSensor::NetworkedSensor(net::Context& context, sensor::SensorNode node, const NetworkedSensorOptions& options)
    : node_(std::move(node)),
      link_(std::make_unique<net::SensorLink>(context, node_.camera().id, options.link)),
      apply_feedback_(options.apply_feedback) {}

int NetworkedSensor::take_feedback(int timeout_ms) {
  int taken = 0;
  while (auto feedback = link_->poll_feedback(timeout_ms)) {
    timeout_ms = 0;
    ++taken;
    if (apply_feedback_)
      node_.apply(*feedback, system_clock_ns()), ++feedback_applied_;  // the sensor's clock at arrival
    if (awaiting_ != 0 && feedback->sensor_stamp == awaiting_) awaiting_ = 0;
  }
  return taken;
}

void NetworkedSensor::published(bool sent, Stamp stamp) {
  if (awaiting_ != 0) ++unanswered_;
  awaiting_ = sent ? stamp : 0;
}

bool NetworkedSensor::publish_poses(PoseView& poses) {
  if (poses.feedback_delay < 0) poses.feedback_delay = link_->last_round_trip();
  const bool sent = link_->send(poses);
  published(sent, poses.stamp);
  return sent;
}

bool NetworkedSensor::publish_cloud(const SemanticCloud& cloud) { return link_->send(cloud); }

bool NetworkedSensor::publish_prepared_poses(net::Bytes& bytes, Stamp stamp, double feedback_delay) {
  const bool sent =
      link_->send_prepared_poses(bytes, stamp, feedback_delay >= 0 ? feedback_delay : link_->last_round_trip());
  published(sent, stamp);
  return sent;
}

bool NetworkedSensor::publish_prepared_cloud(net::Bytes& bytes, Stamp stamp) {
  return link_->send_prepared_cloud(bytes, stamp);
}

sensor::SensorOutput NetworkedSensor::publish_output(sensor::SensorOutput output) {
  publish_poses(output.poses);
  return output;
}

sensor::SensorOutput NetworkedSensor::process_and_publish(const sensor::SensorFrame& frame) {
  return publish_output(node_.process(frame));
}

sensor::SensorOutput NetworkedSensor::process_and_publish(const sensor::HeatmapFrame& frame) {
  return publish_output(node_.process(frame));
}

NetworkedSensorReport NetworkedSensor::report() const {
  NetworkedSensorReport r;
  r.id = link_->id();
  r.rgbd = node_.camera().kind == CameraKind::kRgbd;
  r.stats = link_->stats();
  r.bad_feedback = link_->feedback_stats().bad;
  r.lost_feedback = link_->feedback_stats().lost;
  r.feedback_applied = feedback_applied_;
  r.feedback_used = node_.counters().feedback_used;
  r.unanswered = unanswered_ + (awaiting_ != 0);
  r.last_round_trip_s = link_->last_round_trip();
  r.round_trips_ms = link_->round_trips_ms();
  r.loops = link_->loops();
  return r;
}

}  // namespace edgescene::runtime
