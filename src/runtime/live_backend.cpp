#include "runtime/live_backend.hpp"

#include <csignal>
#include <iostream>

#include "backend/map/snapshot.hpp"
#include "net/recorder.hpp"
#include "viewer/viewer_server.hpp"

namespace edgescene::runtime {

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }
}  // namespace

const std::atomic<bool>& stop_requested() { return g_stop; }
void install_stop_signals() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

struct LiveBackend::Viewer {
  viewer::ViewerServer server;
  explicit Viewer(const viewer::ViewerOptions& o) : server(o) {}
};

LiveBackend::LiveBackend(Rig rig, const LiveBackendOptions& options, const map::VoxelMap* prior)
    : rig_(rig), options_(options), node_(std::move(rig), options.node, prior) {}

LiveBackend::~LiveBackend() { stop(); }

void LiveBackend::start() {
  ctx_ = std::make_unique<net::Context>();
  net::BackendServiceOptions service_options = options_.service;
  if (service_options.sockets.curve) {
    std::vector<std::string> keys;
    for (const net::AuthorisedKey& k : options_.authorised_keys) {
      keys.push_back(k.public_key);
      auto& ids = service_options.camera_ids_by_key[k.public_key];
      ids.insert(ids.end(), k.camera_ids.begin(), k.camera_ids.end());
      if (k.camera_ids.empty()) ids.clear(), ids.shrink_to_fit();  // a bare key line: any id
    }
    ctx_->authorise(std::move(keys));
  }
  service_ = std::make_unique<net::BackendService>(node_, ctx_.get(), service_options);
  if (options_.viewer_port >= 0) start_viewer();
  started_ns_ = net::steady_ns();
  const std::shared_ptr<net::Recorder> recorder = start_outputs();
  service_->on_result = [this](const pose3d::PoseFrameResult& r) {
    if (extra_result_) extra_result_(r);
    if (mcap_) mcap_->on_result(r);
    const std::int64_t now = net::steady_ns();
    if (viewer_ && to_seconds(now - last_persons_ns_) >= 1.0 / options_.persons_hz) {
      last_persons_ns_ = now;
      viewer_->server.broadcast(viewer::persons_json(r.fused, r.feedback));
    }
  };
  service_->on_map = [this](const map::MapUpdate& u) {
    if (mcap_) mcap_->on_map(u);
    if (!viewer_) return;
    const std::int64_t now = net::steady_ns();
    if (last_map_ns_ && to_seconds(now - last_map_ns_) < options_.viewer_map_period_s) return;
    last_map_ns_ = now;
    std::string j = viewer::map_json(u, node_.map().resolution());
    viewer_->server.broadcast(j);
    std::lock_guard lock(mutex_);
    last_map_json_ = std::move(j);
  };
  thread_ = std::thread([this, recorder] {
    while (!stop_) {
      service_->poll(20);
      if (to_seconds(net::steady_ns() - last_status_ns_) >= 1.0) make_status();
      save_periodic_snapshot();
    }
    service_->flush_clouds();
    if (snapshot_writer_.joinable()) snapshot_writer_.join();
    make_status();
    if (recorder) recorder->flush();
    if (mcap_) mcap_->close();
  });
}

void LiveBackend::start_viewer() {
  viewer::ViewerOptions viewer_options;
  viewer_options.port = options_.viewer_port;
  viewer_options.bind = options_.viewer_bind;
  viewer_options.token = options_.viewer_token;
  viewer_ = std::make_unique<Viewer>(viewer_options);
  viewer_->server.start();
  if (!viewer_->server.has_three())
    std::cerr << "viewer: three.js not found (run scripts/fetch_web); the page will not render\n";
  const std::string scene = viewer::scene_json(rig_);
  viewer_->server.set_greeting([this, scene] {
    std::lock_guard lock(mutex_);
    std::vector<std::string> first{scene};
    if (!last_map_json_.empty()) first.push_back(last_map_json_);
    return first;
  });
}

/// The recorder, the Foxglove server and the MCAP output, tapped into every incoming message.
std::shared_ptr<net::Recorder> LiveBackend::start_outputs() {
  std::shared_ptr<net::Recorder> recorder;
  if (!options_.record.empty()) recorder = std::make_shared<net::Recorder>(options_.record);
  if (options_.foxglove_port >= 0) {
    viewer::FoxgloveOptions foxglove_options;
    foxglove_options.port = options_.foxglove_port;
    foxglove_options.bind = options_.viewer_bind;
    foxglove_options.token = options_.viewer_token;
    foxglove_ = std::make_unique<FoxgloveOutput>(foxglove_options);
  }
  if (!options_.mcap.empty() || foxglove_)
    mcap_ = std::make_shared<McapOutput>(options_.mcap, rig_, McapOutputOptions{}, foxglove_.get());
  if (recorder || mcap_)
    service_->set_tap([recorder, mcap = mcap_, t0 = started_ns_](const net::Received& m) {
      if (recorder) recorder->write(net::steady_ns() - t0, m);
      if (mcap) mcap->on_raw(m);
    });
  return recorder;
}

void LiveBackend::save_periodic_snapshot() {  // backend thread: the map is not being written now
  if (options_.snapshot.empty() || options_.snapshot_period_s <= 0) return;
  const std::int64_t now = net::steady_ns();
  if (to_seconds(now - (last_snapshot_ns_ ? last_snapshot_ns_ : started_ns_)) < options_.snapshot_period_s) return;
  last_snapshot_ns_ = now;
  if (snapshot_writer_.joinable()) snapshot_writer_.join();  // the previous write (long done after a period)
  // Encoding copies the map (≈ 4 ms for 41 k voxels, measured); the file write (≈ 2–3 ms more) runs
  // on its own thread, so the backend thread pauses only for the copy.
  auto bytes = std::make_shared<std::vector<std::uint8_t>>(map::encode_snapshot(node_.map()));
  snapshot_ms_max_ = std::max(snapshot_ms_max_, to_seconds(net::steady_ns() - now) * 1e3);
  snapshot_writer_ = std::thread([this, bytes] {
    try {
      map::write_snapshot(*bytes, options_.snapshot);
      ++snapshots_;
    } catch (const std::exception& e) {  // a full disk must not stop the backend: counted, said once
      if (snapshot_errors_++ == 0)
        std::cerr << "backend: map snapshot failed (" << e.what() << "); counted in the summary\n";
    }
  });
}

void LiveBackend::stop() {
  if (thread_.joinable()) {
    stop_ = true;
    thread_.join();
  }
  // Also when start() threw after the viewer started: its greeting reads this object's members.
  // ViewerServer::stop closes everything on the viewer's own thread and is idempotent.
  if (viewer_) viewer_->server.stop();
  if (foxglove_) foxglove_->stop();
}

int LiveBackend::viewer_port() const { return viewer_ ? viewer_->server.port() : -1; }

std::string LiveBackend::foxglove_url() const {
  return foxglove_ ? runtime::foxglove_url(options_.viewer_bind, foxglove_->port(), options_.viewer_token) : "";
}

std::string LiveBackend::viewer_url() const {
  if (!viewer_) return "";
  const std::string& b = options_.viewer_bind;
  const bool named = !b.empty() && b != "0.0.0.0" && b != "::" && b != "127.0.0.1" && b != "::1";
  const std::string host = !named ? "localhost" : b.find(':') != std::string::npos ? "[" + b + "]" : b;
  std::string url = "http://" + host + ":" + std::to_string(viewer_->server.port()) + "/";
  if (!options_.viewer_token.empty()) url += "?token=" + options_.viewer_token;
  return url;
}

nlohmann::json LiveBackend::sensor_status(std::int64_t now, double dt, viewer::Status& status) {
  nlohmann::json sensors = nlohmann::json::object();
  for (const auto& [id, t] : service_->sensors()) {
    viewer::SensorStatus x;
    x.id = id;
    x.connected = to_seconds(now - t.last_seen_ns) <= options_.service.connected_timeout_s;
    auto& [p0, c0] = last_counts_[id];
    auto& b0 = last_bytes_[id];
    const std::uint64_t bytes = t.pose_bytes + t.cloud_bytes;
    if (dt > 0) {
      x.pose_hz = (t.poses - p0) / dt;
      x.cloud_hz = (t.clouds - c0) / dt;
      x.kBps = static_cast<double>(bytes - b0) / 1e3 / dt;
    }
    p0 = t.poses, c0 = t.clouds, b0 = bytes;
    status.sensors.push_back(x);
    const double life = std::max(1e-9, to_seconds(t.last_seen_ns - t.first_seen_ns));
    sensors[id] = {{"poses", t.poses},
                   {"clouds", t.clouds},
                   {"pose_bytes", t.pose_bytes},
                   {"cloud_bytes", t.cloud_bytes},
                   {"kBps", static_cast<double>(bytes) / 1e3 / life}};
  }
  return sensors;
}

nlohmann::json LiveBackend::run_summary(std::int64_t now, double run_s, nlohmann::json sensors, nlohmann::json rejected,
                                        long dropped) const {
  const net::ReceiverStats& rs = service_->receiver_stats();
  return {{"run_s", run_s},
          {"sensors", std::move(sensors)},
          {"received", rs.received},
          {"bad", rs.bad},
          {"lost", rs.lost},
          {"restarts", rs.restarts},
          {"fused_frames", service_->fused_frames()},
          {"stale_at_start", service_->stale_at_start()},
          {"feedback_sent", service_->feedback_sent()},
          {"output_dropped", service_->output_dropped()},
          {"clouds_integrated", service_->clouds_integrated()},
          {"clouds_superseded", service_->clouds_superseded()},
          {"clouds_dropped", service_->clouds_superseded()},
          {"cloud_gap_max_s", service_->cloud_gap_max_s(now)},
          {"stale_views", service_->stale_views()},
          {"seq_jumps", rs.seq_jumps},
          {"dropped", dropped},
          {"rejected", std::move(rejected)},
          {"curve_accepted", ctx_->zap_accepted()},
          {"curve_refused", ctx_->zap_refused()},
          {"integrate_ms_total", service_->integrate_ms_total()},
          {"cloud_points_masked", service_->masked_points()},
          {"integrate_ms_max", service_->integrate_ms_max()},
          {"map_updates", service_->map_updates()},
          {"map_update_ms_max", service_->map_update_ms_max()},
          {"deferred_occlusion_ms_total", service_->occlusion_ms_total()},
          {"deferred_occlusion_ms_max", service_->occlusion_ms_max()},
          {"map_voxels", node_.map().size()},
          {"rejected_views", node_.rejected_views()},
          {"rejected_clouds", node_.rejected_clouds()},
          {"snapshots", snapshots_.load()},
          {"snapshot_errors", snapshot_errors_.load()},
          {"snapshot_ms_max", snapshot_ms_max_}};
}

void LiveBackend::make_status() {  // backend thread
  const std::int64_t now = net::steady_ns();
  const double dt = last_status_ns_ ? to_seconds(now - last_status_ns_) : to_seconds(now - started_ns_);
  viewer::Status status;
  nlohmann::json sensors = sensor_status(now, dt, status);
  const double run_s = std::max(1e-9, to_seconds(now - started_ns_));
  status.fused_hz = dt > 0 ? (service_->fused_frames() - last_fused_) / dt : 0;
  last_fused_ = service_->fused_frames();
  status.latency_p50_ms = service_->reported_delay_ms(0.5);
  status.latency_p99_ms = service_->reported_delay_ms(0.99);
  const net::ReceiverStats& rs = service_->receiver_stats();
  const net::Rejections rejected = service_->rejections();
  nlohmann::json rejected_json = nlohmann::json::object();
  for (const auto& [reason, n] : rejected.items()) {
    rejected_json[std::string(reason)] = n;
    status.rejected[std::string(reason)] = n;
  }
  rejected_json["total"] = rejected.total();
  status.lost = rs.lost;
  status.bad = rejected.total();
  // Every message that was valid but did not get through: lost on the way in, outputs refused at the HWM,
  // clouds replaced by a newer one before the map took them, pose lists too late for their frame set.
  const long dropped = rs.lost + service_->output_dropped() + service_->clouds_superseded() + service_->stale_views();
  status.dropped = dropped;
  status.voxels = static_cast<long>(node_.map().size());
  last_status_ns_ = now;
  nlohmann::json sum = run_summary(now, run_s, std::move(sensors), std::move(rejected_json), dropped);
  if (service_->stale_at_start() > 0 && !said_stale_) {
    said_stale_ = true;
    std::cerr << "backend: dropping frames stamped before it started (queued while it was down; stale_at_start "
                 "in the summary)\n";
  }
  if (viewer_) viewer_->server.broadcast(viewer::status_json(status));
  std::lock_guard lock(mutex_);
  status_ = std::move(status);
  summary_ = std::move(sum);
}

viewer::Status LiveBackend::status() const {
  std::lock_guard lock(mutex_);
  return status_;
}

nlohmann::json LiveBackend::summary() const {
  std::lock_guard lock(mutex_);
  nlohmann::json j = summary_;
  if (mcap_ && !options_.mcap.empty() && !thread_.joinable()) j["mcap"] = mcap_->summary();
  if (foxglove_) j["foxglove"] = foxglove_->summary();
  return j;
}

}  // namespace edgescene::runtime
