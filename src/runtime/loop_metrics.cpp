#include "runtime/loop_metrics.hpp"

#include "eval/metrics/person_distance.hpp"

#include <algorithm>
#include <cmath>
#include <array>
#include <iterator>
#include <limits>
#include <map>

namespace edgescene::runtime {

nlohmann::json loop_report(const SimSensorReport& r) {
  std::vector<double> all;
  double rgbd_sum = 0, rgb_sum = 0;
  int rgbd_n = 0, rgb_n = 0;
  long sent = 0, dropped = 0, lost = 0, feedback = 0;
  for (const auto& s : r.sensors) {
    all.insert(all.end(), s.round_trips_ms.begin(), s.round_trips_ms.end());
    const double kBps = static_cast<double>(s.stats.pose_bytes + s.stats.cloud_bytes) / 1e3 / std::max(1e-9, r.total_s);
    (s.rgbd ? rgbd_sum : rgb_sum) += kBps;
    (s.rgbd ? rgbd_n : rgb_n) += 1;
    sent += s.stats.poses_sent + s.stats.clouds_sent;
    dropped += s.stats.dropped;
    lost += s.lost_feedback;
    feedback += s.stats.feedback;
  }
  double mean = 0;
  for (double x : all) mean += x;
  auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  const double rgbd = rgbd_n ? rgbd_sum / rgbd_n : std::nan("");
  return {{"p50_ms", num(percentile(all, 0.5))},
          {"p99_ms", num(percentile(all, 0.99))},
          {"max_ms", num(all.empty() ? std::nan("") : *std::max_element(all.begin(), all.end()))},
          {"mean_ms", num(all.empty() ? std::nan("") : mean / static_cast<double>(all.size()))},
          {"samples", all.size()},
          {"bandwidth_kBps", {{"rgbd", num(rgbd)}, {"rgb", num(rgb_n ? rgb_sum / rgb_n : std::nan(""))}}},
          {"raw_rgbd_kBps", kRawRgbdKBps},
          {"rgbd_fraction_of_raw_pct", num(100 * rgbd / kRawRgbdKBps)},
          {"sent", sent},
          {"feedback_received", feedback},
          {"dropped_at_sensor", dropped},
          {"feedback_lost", lost},
          {"late_frames", r.late_ticks},
          {"frames", r.frames},
          {"achieved_hz", num(r.total_s > 0 ? static_cast<double>(r.frames) / r.total_s : std::nan(""))},
          {"sim_ms_per_frame", r.sim_ms},
          {"sensor_ms_per_frame", r.sensor_ms}};
}

nlohmann::json stage_breakdown(const SimSensorReport& r, const std::deque<net::LoopTrace>& traces) {
  std::map<std::pair<std::string, Stamp>, const net::LoopTrace*> by_loop;
  for (const auto& t : traces) by_loop[{t.camera_id, t.stamp}] = &t;
  static constexpr const char* kStages[] = {"to_backend", "decode", "wait_set", "fusion", "send", "to_sensor"};
  constexpr std::size_t kN = std::size(kStages);
  std::vector<std::array<double, kN>> loops;
  std::vector<double> totals;
  for (const auto& s : r.sensors)
    for (const net::LoopSample& l : s.loops) {
      const auto it = by_loop.find({s.id, l.stamp});
      if (it == by_loop.end()) continue;
      const net::LoopTrace& t = *it->second;
      const std::int64_t at[] = {l.sent_ns,  t.received_ns, t.decoded_ns, t.complete_ns,
                                 t.fused_ns, t.sent_ns,     l.received_ns};
      std::array<double, kN> d{};
      for (std::size_t k = 0; k < kN; ++k) d[k] = static_cast<double>(at[k + 1] - at[k]) * 1e-6;
      loops.push_back(d);
      totals.push_back(static_cast<double>(l.received_ns - l.sent_ns) * 1e-6);
    }
  nlohmann::json j{{"samples", loops.size()}};
  if (loops.empty()) return j;
  const double p99 = percentile(totals, 0.99);
  nlohmann::json slow = nlohmann::json::object();
  std::size_t n_slow = 0;
  for (std::size_t i = 0; i < loops.size(); ++i) n_slow += totals[i] >= p99;
  for (std::size_t k = 0; k < kN; ++k) {
    std::vector<double> v(loops.size());
    double sum = 0, sum_slow = 0;
    for (std::size_t i = 0; i < loops.size(); ++i) {
      v[i] = loops[i][k];
      sum += v[i];
      if (totals[i] >= p99) sum_slow += v[i];
    }
    j[kStages[k]] = {{"p50_ms", percentile(v, 0.5)},
                     {"p99_ms", percentile(v, 0.99)},
                     {"mean_ms", sum / static_cast<double>(v.size())},
                     {"max_ms", *std::max_element(v.begin(), v.end())}};
    slow[kStages[k]] = sum_slow / static_cast<double>(std::max<std::size_t>(n_slow, 1));
  }
  slow["loops"] = n_slow;
  slow["round_trip_ms_from"] = p99;
  j["slowest_1pct"] = slow;
  return j;
}

TruthMetrics::TruthMetrics(const DemoWorld& world, double warmup_s) : world_(world), warmup_s_(warmup_s) {}

void TruthMetrics::add(const pose3d::PoseFrameResult& r) {
  if (start_ == 0) start_ = r.stamp;
  if (to_seconds(r.stamp - start_) < warmup_s_) return;  // tracks are still being born
  ++frames_;
  const Persons3D truth = truth_at(world_, r.stamp);
  const Rig& rig = world_.rig;
  for (const Person3D& g : truth.persons) {
    ++truth_;
    double best = std::numeric_limits<double>::infinity();
    const Person3D* match = nullptr;
    for (const Person3D& p : r.fused.persons)
      if (double d = eval::coco_mean_distance(g, p); d < best) best = d, match = &p;
    if (!match || best > eval::kPersonMatchDistance) continue;
    ++matched_;
    for (int j = 0; j < kNumCocoJoints; ++j) {
      if (!match->joints[j].valid()) continue;
      err_m_ += (match->joints[j].pos - g.joints[j].pos).norm();
      ++joints_;
      for (const Camera& c : rig.cameras) {
        const auto a = c.project(match->joints[j].pos), b = c.project(g.joints[j].pos);
        if (!a || !b || !c.in_image(*b)) continue;
        reproj_px_ += (*a - *b).norm();
        ++reproj_n_;
      }
    }
  }
}

nlohmann::json TruthMetrics::json() const {
  auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  return {{"mpjpe_mm", num(joints_ ? 1e3 * err_m_ / joints_ : std::nan(""))},
          {"reproj_px", num(reproj_n_ ? reproj_px_ / reproj_n_ : std::nan(""))},
          {"detected_pct", num(truth_ ? 100.0 * matched_ / truth_ : std::nan(""))},
          {"frames", frames_}};
}

}  // namespace edgescene::runtime
