#include "net/backend_service.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <vector>

#include "core/system_clock.hpp"
#include "net/wire_text.hpp"

namespace edgescene::net {

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

BackendService::BackendService(BackendNode& node, Context* context, const BackendServiceOptions& options)
    : node_(node), options_(options), queue_(options.cloud_queue), gate_(options.stamps) {
  if (context) {
    sub_ = std::make_unique<Subscriber>(*context, options.listen, true, options.sockets);
    for (const char* t : {"poses/", "cloud/"}) sub_->subscribe(t);
    pub_ = std::make_unique<Publisher>(*context, next_port(options.listen), true, options.sockets);
    sender_ = std::make_unique<MessageSender>(*pub_);
    start_clock_ns_ = system_clock_ns();
  }
  receiver_ = std::make_unique<MessageReceiver>(sub_.get());
  receiver_->defer_sequences(true);  // only messages that pass admit() move the sequence state
}

BackendService::~BackendService() = default;

bool BackendService::poll(int timeout_ms) {
  if (!sub_) return false;
  receiver_->set_tap(tap_);
  std::optional<Incoming> in = receiver_->receive(timeout_ms);
  receiver_stats_ = receiver_->stats();
  if (!in) return false;
  process(std::move(*in));
  receiver_stats_ = receiver_->stats();
  return true;
}

void BackendService::run(const std::atomic<bool>& stop) {
  while (!stop) poll(50);
}

void BackendService::handle(Received raw) {
  if (tap_) tap_(raw);
  std::optional<Incoming> in = receiver_->accept(std::move(raw));
  if (in) process(std::move(*in));
  receiver_stats_ = receiver_->stats();
}

void BackendService::reject(long& counter, const char* why, const Incoming& in) {
  ++counter;
  if (logged_reasons_[why]) return;  // a flood must not flood the log: once per reason, then counted only
  logged_reasons_[why] = true;
  std::cerr << "backend: rejected a message on topic " << escaped(in.topic) << " (" << why
            << "); further ones are counted in the summary's \"rejected\"\n";
}

bool BackendService::admit(const Incoming& in) {
  const auto* view = std::get_if<PoseView>(&in.message.body);
  const auto* cloud = std::get_if<SemanticCloud>(&in.message.body);
  if (!view && !cloud) {
    reject(rejected_.wrong_topic, "not a pose list or a cloud", in);
    return false;
  }
  const std::string& id = view ? view->camera_id : cloud->sensor_id;
  if (in.topic != (view ? poses_topic(id) : cloud_topic(id))) {
    reject(rejected_.wrong_topic, "type or camera id does not match the topic", in);
    return false;
  }
  if (!node_.rig().find(id)) {
    reject(rejected_.unknown_camera, "camera id not in the rig", in);
    return false;
  }
  if (!options_.camera_ids_by_key.empty()) {
    auto it = options_.camera_ids_by_key.find(in.user_id);
    const bool bound = it != options_.camera_ids_by_key.end() &&
                       (it->second.empty() || std::find(it->second.begin(), it->second.end(), id) != it->second.end());
    if (!bound) {
      reject(rejected_.unauthorised_camera, "the sender's key may not publish as this camera id", in);
      return false;
    }
  }
  switch (gate_.check(in.topic, view ? view->stamp : cloud->stamp, system_clock_ns(), view != nullptr)) {
    case StampVerdict::kAccepted:
      return true;
    case StampVerdict::kTooFarBehind:
      reject(rejected_.stamp_behind, "stamp too far behind the backend's clock", in);
      return false;
    case StampVerdict::kTooFarAhead:
      reject(rejected_.stamp_ahead, "stamp too far ahead of the backend's clock", in);
      return false;
    case StampVerdict::kJumpedAhead:
      reject(rejected_.stamp_ahead, "stamp jumped ahead of its sensor's clock", in);
      return false;
  }
  return false;
}

bool BackendService::drop_stale_at_start(const Incoming& in) {
  if (start_clock_ns_ == 0) return false;
  Stamp stamp = 0;
  if (const auto* v = std::get_if<PoseView>(&in.message.body))
    stamp = v->stamp;
  else if (const auto* c = std::get_if<SemanticCloud>(&in.message.body))
    stamp = c->stamp;
  else
    return false;
  if (!net::stale_at_start(stamp, start_clock_ns_, options_.stale_at_start_s)) return false;
  ++stale_at_start_;
  return true;
}

void BackendService::process(Incoming in) {
  if (drop_stale_at_start(in)) return;
  if (!admit(in)) return;
  receiver_->note_sequence(in.topic, in.message.header.seq);
  const std::int64_t now = steady_ns();
  if (auto* view = std::get_if<PoseView>(&in.message.body))
    process_poses(in, *view, now);
  else
    process_cloud(in, std::move(std::get<SemanticCloud>(in.message.body)), now);
}

void BackendService::process_poses(const Incoming& in, const PoseView& pose_view, std::int64_t now) {
  const PoseView* view = &pose_view;
  SensorTraffic& s = sensors_[view->camera_id];
  if (s.first_seen_ns == 0) s.first_seen_ns = now;
  s.last_seen_ns = now;
  ++s.poses;
  s.pose_bytes += in.bytes;
  if (view->feedback_delay >= 0) {
    delays_ms_.push_back(view->feedback_delay * 1e3);
    if (static_cast<int>(delays_ms_.size()) > options_.delay_window) delays_ms_.pop_front();
  }
  if (options_.trace_loops > 0) {
    auto& a = arrivals_[view->camera_id];
    a.emplace_back(view->stamp, in.received_ns ? in.received_ns : now, now);
    while (a.size() > 64) a.pop_front();
  }
  latest_stamp_ = std::max(latest_stamp_, view->stamp);
  std::optional<pose3d::PoseFrameResult> result = node_.push(*view);
  if (!result) return;  // nothing else on the pose path: map outputs wait for the gap after a frame set
  const std::int64_t fused = steady_ns();
  ++fused_frames_;
  last_fused_stamp_ = result->stamp;
  if (sender_) {
    const Stamp sent = steady_ns();
    for (const Feedback& f : result->feedback) {
      sender_->send(feedback_topic(f.camera_id), f, sent);
      if (options_.trace_loops <= 0) continue;
      auto it = arrivals_.find(f.camera_id);
      if (it == arrivals_.end()) continue;
      for (const auto& [stamp, received, decoded] : it->second)
        if (stamp == f.sensor_stamp) {
          traces_.push_back({f.camera_id, stamp, received, decoded, now, fused, steady_ns()});
          if (static_cast<int>(traces_.size()) > options_.trace_loops) traces_.pop_front();
          break;
        }
    }
    sender_->send(kPersonsTopic, result->fused, sent);
  }
  if (on_result) on_result(*result);
  const double occlusion_ms = node_.refresh_occlusion();  // 0 unless deferred_occlusion
  occlusion_ms_max_ = std::max(occlusion_ms_max_, occlusion_ms);
  occlusion_ms_total_ += occlusion_ms;
  if (current_ || !queue_.empty()) integrate_slice(static_cast<std::size_t>(options_.cloud_points_per_gap));
  publish_map_update();
}

void BackendService::process_cloud(const Incoming& in, SemanticCloud cloud, std::int64_t now) {
  SensorTraffic& s = sensors_[cloud.sensor_id];
  if (s.first_seen_ns == 0) s.first_seen_ns = now;
  s.last_seen_ns = now;
  ++s.clouds;
  s.cloud_bytes += in.bytes;
  CloudGap& g = cloud_gaps_[cloud.sensor_id];
  if (g.last_integrated_ns == 0) g.last_integrated_ns = now;  // the first cloud's wait counts as a gap
  g.last_received_ns = now;
  latest_stamp_ = std::max(latest_stamp_, cloud.stamp);
  queue_.push(std::move(cloud));
  if (!options_.defer_clouds || to_seconds(latest_stamp_ - last_fused_stamp_) > options_.idle_poses_s) {
    flush_clouds();
    publish_map_update();
  }
}

// Decided by stamps (MapPublisher: at most once per period of sensor time) and called only after a fused
// frame set's feedback went out or after clouds were integrated outside a gap, so a replay builds the
// same outputs at the same points. Building one walks the whole map (ms): never on the pose path.
void BackendService::publish_map_update() {
  const std::int64_t t0 = steady_ns();
  std::optional<map::MapUpdate> update = node_.map_update(latest_stamp_);
  if (!update) return;
  if (sender_) sender_->send(kMapTopic, *update, steady_ns());
  if (on_map) on_map(*update);
  ++map_updates_;
  map_update_ms_max_ = std::max(map_update_ms_max_, (steady_ns() - t0) * 1e-6);
}

void BackendService::integrate_slice(std::size_t max_points) {
  while (max_points > 0) {
    if (!current_) {
      current_ = queue_.take();
      pending_offset_ = 0;
      if (!current_) break;
    }
    const SemanticCloud& c = *current_;
    const std::size_t n = std::min(max_points, c.size() - pending_offset_);
    CloudResult r;
    if (pending_offset_ == 0 && n == c.size()) {
      r = node_.push(c);
    } else {
      SemanticCloud slice;
      slice.sensor_id = c.sensor_id;
      slice.stamp = c.stamp;
      slice.num_classes = c.num_classes;
      slice.points.assign(c.points.begin() + pending_offset_, c.points.begin() + pending_offset_ + n);
      slice.probs.assign(c.probs.begin() + pending_offset_ * c.num_classes,
                         c.probs.begin() + (pending_offset_ + n) * c.num_classes);
      r = node_.push(slice);
    }
    integrate_ms_ += r.ms;
    masked_points_ += static_cast<long>(r.masked_points);
    integrate_ms_max_ = std::max(integrate_ms_max_, r.ms);
    pending_offset_ += n;
    max_points -= std::min(max_points, std::max<std::size_t>(n, 1));
    if (pending_offset_ >= c.size()) {
      const std::int64_t now = steady_ns();
      CloudGap& g = cloud_gaps_[c.sensor_id];
      if (g.last_integrated_ns) g.max_gap_s = std::max(g.max_gap_s, to_seconds(now - g.last_integrated_ns));
      g.last_integrated_ns = now;
      current_.reset();
      pending_offset_ = 0;
      ++clouds_integrated_;
    }
  }
}

double BackendService::cloud_gap_max_s(std::int64_t now) const {
  double m = 0;
  for (const auto& [id, g] : cloud_gaps_) {
    m = std::max(m, g.max_gap_s);
    if (g.last_received_ns > g.last_integrated_ns) m = std::max(m, to_seconds(now - g.last_integrated_ns));
  }
  return m;
}

Rejections BackendService::rejections() const {
  Rejections r = rejected_;
  r.decode = receiver_->stats().bad;
  r.malformed_frames = sub_ ? sub_->malformed() : 0;
  return r;
}

long BackendService::stale_views() const { return node_.sync_dropped(); }

void BackendService::flush_clouds() { integrate_slice(SIZE_MAX); }

int BackendService::connected(std::int64_t now) const {
  int n = 0;
  for (const auto& [id, s] : sensors_)
    if (to_seconds(now - s.last_seen_ns) <= options_.connected_timeout_s) ++n;
  return n;
}

long BackendService::feedback_sent() const { return pub_ ? pub_->sent() : 0; }
long BackendService::output_dropped() const { return pub_ ? pub_->dropped() : 0; }

double BackendService::reported_delay_ms(double q) const {
  if (delays_ms_.empty()) return -1;
  std::vector<double> v(delays_ms_.begin(), delays_ms_.end());
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::clamp<std::size_t>(rank, 1, v.size()) - 1];
}

}  // namespace edgescene::net
