#pragma once
// What `demo` and `bench latency` report about a run: loop latency percentiles, per-sensor bandwidth
// against the raw RGB-D video a sensor replaces, and (demo) accuracy against the simulator's truth.
#include <nlohmann/json.hpp>
#include <vector>

#include <deque>

#include "core/order_statistics.hpp"
#include "runtime/networked_sensor.hpp"
#include "net/backend_service.hpp"
#include "backend/pose3d/pose_pipeline.hpp"
#include "runtime/demo_world.hpp"

namespace edgescene::runtime {

/// kB/s of a raw 848×480 RGB-D stream at 30 Hz: 3 bytes RGB + 2 bytes depth per pixel (D455, DESIGN).
constexpr double kRawRgbdKBps = 848.0 * 480.0 * 5.0 * 30.0 / 1e3;

/// {"p50_ms","p99_ms","max_ms","mean_ms","samples","bandwidth_kBps":{"rgbd","rgb"},"raw_rgbd_kBps",
///  "rgbd_fraction_of_raw_pct","sent","dropped_at_sensor","feedback_lost","late_frames"}
nlohmann::json loop_report(const SimSensorReport& report);

/// Where the loop's time goes (bench latency: sensors and backend in one process, one steady clock):
/// the sensors' loops joined with the backend's traces by (camera, stamp), split into stages that add up
/// to the round trip — to_backend (publish → off the backend's socket: transport and queueing behind
/// the backend's other work), decode, wait_set (the other sensors' views of the frame set), fusion
/// (BackendNode::push of the completing view: sync, fusion, feedback with occlusion queries), send
/// (feedback encoded and handed to ZeroMQ, this sensor's after those before it) and to_sensor (transport
/// and the sensor thread). Per stage {"p50_ms","p99_ms","mean_ms","max_ms"}; "slowest_1pct" holds each
/// stage's mean over the loops at or above the p99 round trip. {"samples": 0} when nothing joined.
nlohmann::json stage_breakdown(const SimSensorReport& report, const std::deque<net::LoopTrace>& traces);

/// Accuracy of the fused persons against the scene's truth (matched within 0.5 m): MPJPE over the
/// COCO-17 joints and the reprojection error into every camera (px, fused vs true joint projections).
class TruthMetrics {
 public:
  TruthMetrics(const DemoWorld& world, double warmup_s);
  void add(const pose3d::PoseFrameResult& result);
  nlohmann::json json() const;

 private:
  const DemoWorld& world_;
  Stamp start_ = 0;
  double warmup_s_;
  double err_m_ = 0, reproj_px_ = 0;
  long joints_ = 0, reproj_n_ = 0, matched_ = 0, truth_ = 0, frames_ = 0;
};

}  // namespace edgescene::runtime
