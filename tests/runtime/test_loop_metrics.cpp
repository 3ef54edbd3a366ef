// Loop metrics of `demo` and `bench latency` (runtime/loop_metrics.hpp) on reports with known contents:
// nearest-rank percentiles, bandwidth per sensor kind, totals, and a stage breakdown that adds up to
// the round trip.
#include <gtest/gtest.h>

#include <cmath>

#include "runtime/loop_metrics.hpp"

namespace edgescene::runtime {
namespace {

SimSensorReport two_sensor_report() {
  SimSensorReport report;
  report.total_s = 10;
  report.frames = 300;
  report.late_ticks = 3;
  NetworkedSensorReport rgbd;
  rgbd.id = "cam_00";
  rgbd.rgbd = true;
  for (int ms = 1; ms <= 100; ++ms) rgbd.round_trips_ms.push_back(ms);
  rgbd.stats.poses_sent = 300;
  rgbd.stats.clouds_sent = 10;
  rgbd.stats.pose_bytes = 150'000;
  rgbd.stats.cloud_bytes = 850'000;
  rgbd.stats.feedback = 100;
  rgbd.stats.dropped = 2;
  rgbd.lost_feedback = 1;
  NetworkedSensorReport rgb;
  rgb.id = "cam_01";
  rgb.stats.poses_sent = 300;
  rgb.stats.pose_bytes = 100'000;
  report.sensors = {rgbd, rgb};
  return report;
}

TEST(LoopMetrics, PercentilesBandwidthAndTotalsOfAKnownReport) {
  const nlohmann::json j = loop_report(two_sensor_report());
  EXPECT_EQ(j["samples"].get<std::size_t>(), 100u);
  EXPECT_DOUBLE_EQ(j["p50_ms"].get<double>(), 50);  // nearest rank: the 50th of 1..100
  EXPECT_DOUBLE_EQ(j["p99_ms"].get<double>(), 99);
  EXPECT_DOUBLE_EQ(j["max_ms"].get<double>(), 100);
  EXPECT_DOUBLE_EQ(j["mean_ms"].get<double>(), 50.5);
  EXPECT_DOUBLE_EQ(j["bandwidth_kBps"]["rgbd"].get<double>(), 100);  // 1 MB over 10 s
  EXPECT_DOUBLE_EQ(j["bandwidth_kBps"]["rgb"].get<double>(), 10);
  EXPECT_NEAR(j["rgbd_fraction_of_raw_pct"].get<double>(), 100.0 * 100 / kRawRgbdKBps, 1e-12);
  EXPECT_EQ(j["sent"].get<long>(), 610);
  EXPECT_EQ(j["dropped_at_sensor"].get<long>(), 2);
  EXPECT_EQ(j["feedback_received"].get<long>(), 100);
  EXPECT_EQ(j["feedback_lost"].get<long>(), 1);
  EXPECT_EQ(j["late_frames"].get<long>(), 3);
  EXPECT_DOUBLE_EQ(j["achieved_hz"].get<double>(), 30);
}

TEST(LoopMetrics, AnEmptyRunHasNullFiguresNotZeros) {
  SimSensorReport report;
  const nlohmann::json j = loop_report(report);
  EXPECT_EQ(j["samples"].get<std::size_t>(), 0u);
  EXPECT_TRUE(j["p50_ms"].is_null());
  EXPECT_TRUE(j["max_ms"].is_null());
  EXPECT_TRUE(j["bandwidth_kBps"]["rgbd"].is_null());
  EXPECT_TRUE(j["achieved_hz"].is_null());
}

TEST(LoopMetrics, StagesOfAJoinedLoopAddUpToItsRoundTrip) {
  SimSensorReport report;
  NetworkedSensorReport sensor;
  sensor.id = "cam_00";
  const std::int64_t ms = 1'000'000;
  sensor.loops = {{1000, 0, 10 * ms}, {2000, 0, 50 * ms}};  // the second has no backend trace
  report.sensors = {sensor};
  std::deque<net::LoopTrace> traces;
  traces.push_back({"cam_00", 1000, 1 * ms, 2 * ms, 4 * ms, 7 * ms, 8 * ms});
  traces.push_back({"cam_01", 2000, 1 * ms, 2 * ms, 4 * ms, 7 * ms, 8 * ms});  // another camera's stamp: not joined
  const nlohmann::json j = stage_breakdown(report, traces);
  ASSERT_EQ(j["samples"].get<std::size_t>(), 1u);
  const std::pair<const char*, double> expected[] = {{"to_backend", 1}, {"decode", 1}, {"wait_set", 2},
                                                     {"fusion", 3},     {"send", 1},   {"to_sensor", 2}};
  double sum = 0;
  for (const auto& [stage, value] : expected) {
    EXPECT_NEAR(j[stage]["p50_ms"].get<double>(), value, 1e-9) << stage;
    sum += j[stage]["mean_ms"].get<double>();
  }
  EXPECT_NEAR(sum, 10, 1e-9);
  EXPECT_EQ(j["slowest_1pct"]["loops"].get<std::size_t>(), 1u);
}

TEST(LoopMetrics, NoJoinedLoopGivesZeroSamples) {
  SimSensorReport report;
  NetworkedSensorReport sensor;
  sensor.id = "cam_00";
  sensor.loops = {{1000, 0, 5}};
  report.sensors = {sensor};
  const nlohmann::json j = stage_breakdown(report, {});
  EXPECT_EQ(j["samples"].get<std::size_t>(), 0u);
  EXPECT_FALSE(j.contains("to_backend"));
}

}  // namespace
}  // namespace edgescene::runtime
