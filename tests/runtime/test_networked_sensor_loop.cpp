// The networked sensor step (runtime/networked_sensor_loop.hpp) in process against an in-process
// LiveBackend on loopback: pose lists out, feedback back and applied, round trips measured; a backend
// that goes away is counted (pose lists without feedback), and a restarted one is rejoined.
#include <gtest/gtest.h>
#include <unistd.h>

#include <memory>
#include <thread>

#include "runtime/demo_world.hpp"
#include "runtime/live_backend.hpp"
#include "runtime/networked_sensor_loop.hpp"
#include "sensor/sensor_node_options.hpp"

namespace edgescene::runtime {
namespace {

// Below Linux's ephemeral port range, apart from test_net's ports (23200–23800).
std::string endpoint(int test) { return "tcp://127.0.0.1:" + std::to_string(24000 + getpid() % 300 * 6 + test * 2); }

DemoWorld small_world() {
  DemoWorldOptions options;
  options.cameras = 2;
  options.persons = 2;
  options.clouds = false;
  options.script_s = 60;
  return make_demo_world(options);
}

std::unique_ptr<LiveBackend> start_backend(const DemoWorld& world, const std::string& listen) {
  LiveBackendOptions options;
  options.service.listen = listen;
  auto backend = std::make_unique<LiveBackend>(world.rig, options);
  backend->start();
  return backend;
}

struct Sensors {
  net::Context context;
  std::vector<NetworkedSensor> all;
  Sensors(const DemoWorld& world, const std::string& backend) {
    NetworkedSensorOptions options;
    options.link.backend = backend;
    for (const Camera& camera : world.rig.cameras) all.emplace_back(context, sensor::SensorNode(camera, {}), options);
  }
  long feedback(std::size_t i) const { return all[i].report().stats.feedback; }
};

/// Publishes frames at their due time (a backend refuses stamps from the future) until `done` or
/// `max_frames`; returns the frames published. Feedback is taken between frames.
template <class Done>
int run_frames(DemoWorld& world, Sensors& sensors, int max_frames, Done done) {
  int frames = 0;
  for (int k = current_frame(world) + 1; frames < max_frames && !done(); ++k, ++frames) {
    std::this_thread::sleep_until(
        std::chrono::system_clock::time_point(std::chrono::nanoseconds(frame_due_ns(world, k))));
    const sim::SimFrame frame = render_frame(world, k);
    for (std::size_t i = 0; i < sensors.all.size(); ++i) sensors.all[i].process_and_publish(frame.views[i].frame);
    for (NetworkedSensor& s : sensors.all) s.take_feedback(5);
  }
  return frames;
}

// 900 frames = 30 s of the 30 Hz clock: a cap against a hang, not a timing (feedback comes within a few frames).
constexpr int kMaxFrames = 900;

TEST(NetworkedSensorLoop, PoseListsGetFeedbackFromAnInProcessBackend) {
  DemoWorld world = small_world();
  const std::string listen = endpoint(0);
  auto backend = start_backend(world, listen);
  Sensors sensors(world, listen);
  const auto all_answered = [&] { return sensors.feedback(0) > 0 && sensors.feedback(1) > 0; };
  const int frames = run_frames(world, sensors, kMaxFrames, all_answered);
  ASSERT_TRUE(all_answered()) << "no feedback within " << frames << " frames";
  for (NetworkedSensor& s : sensors.all) s.take_feedback(300);  // the last frame's feedback in flight
  backend->stop();
  const nlohmann::json summary = backend->summary();
  EXPECT_GT(summary["fused_frames"].get<long>(), 0) << summary.dump();
  EXPECT_EQ(summary["bad"].get<long>(), 0);
  for (std::size_t i = 0; i < sensors.all.size(); ++i) {
    const NetworkedSensorReport r = sensors.all[i].report();
    EXPECT_EQ(r.id, world.rig.cameras[i].id);
    EXPECT_EQ(r.stats.poses_sent + r.stats.dropped, frames);  // every publish counted one way or the other
    EXPECT_EQ(r.feedback_applied, r.stats.feedback);          // every feedback of this sensor given to its node
    EXPECT_GT(r.last_round_trip_s, 0);
    ASSERT_FALSE(r.round_trips_ms.empty());
    EXPECT_EQ(r.round_trips_ms.size(), r.loops.size());
    for (const net::LoopSample& loop : r.loops) EXPECT_GT(loop.received_ns, loop.sent_ns);
    EXPECT_EQ(r.bad_feedback, 0);
    // The backend heard this sensor: never more pose lists than were sent.
    const long heard = summary["sensors"][r.id]["poses"].get<long>();
    EXPECT_GT(heard, 0);
    EXPECT_LE(heard, r.stats.poses_sent);
  }
}

TEST(NetworkedSensorLoop, ADroppedBackendIsCountedAndARestartedOneIsRejoined) {
  DemoWorld world = small_world();
  const std::string listen = endpoint(1);
  auto backend = start_backend(world, listen);
  Sensors sensors(world, listen);
  ASSERT_TRUE(
      (run_frames(world, sensors, kMaxFrames, [&] { return sensors.feedback(0) > 0; }), sensors.feedback(0) > 0));
  backend.reset();  // stopped and gone: nothing answers
  while (sensors.all[0].take_feedback(300) > 0) {
  }  // feedback already on its way when it went
  const NetworkedSensorReport before = sensors.all[0].report();
  constexpr int kDropped = 30;
  EXPECT_EQ(run_frames(world, sensors, kDropped, [] { return false; }),
            kDropped);  // publishing goes on: no throw, no stall
  const NetworkedSensorReport during = sensors.all[0].report();
  EXPECT_EQ(during.stats.poses_sent + during.stats.dropped - before.stats.poses_sent - before.stats.dropped, kDropped);
  EXPECT_EQ(during.stats.feedback, before.stats.feedback);
  // Every pose list of the outage went unanswered (the one still awaiting at the end included).
  EXPECT_GE(during.unanswered - before.unanswered, kDropped - 1);
  // A backend started again on the same address: the sensor's sockets reconnect on their own.
  backend = start_backend(world, listen);
  run_frames(world, sensors, kMaxFrames, [&] { return sensors.feedback(0) > during.stats.feedback; });
  EXPECT_GT(sensors.feedback(0), during.stats.feedback) << "no feedback from the restarted backend";
  backend->stop();
}

}  // namespace
}  // namespace edgescene::runtime
