// A default backend process (viewer on) under forged messages from an unauthenticated publisher: one
// pose list stamped an hour ahead and one whose camera id is not UTF-8. The backend keeps answering the
// honest sensors, exits 0 with its summary, and counts both rejections.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "net/channel.hpp"
#include "net/codec.hpp"
#include "net/transport.hpp"
#include "cli_process.hpp"
#include "test_data.hpp"

namespace edgescene::net {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::read_json;
using test::spawn;
using test::wait_for;

fs::path tmp(const std::string& name) { return ::edgescene::test::temp_path("test_hostile", name); }
std::string endpoint() { return "tcp://127.0.0.1:" + std::to_string(26200 + getpid() % 300 * 2); }

Received forged(const std::string& id, Stamp stamp) {
  PoseView v;
  v.camera_id = id;
  v.stamp = stamp;
  const Bytes b = encode(v, Header{1'000'000'000, 0});  // and a sequence number far ahead
  return Received{poses_topic(id), std::vector<std::uint8_t>(b.begin(), b.end()), {}};
}

TEST(ProcessesHostile, ForgedFutureAndNonUtf8PoseListsAreCountedAndTheBackendKeepsAnswering) {
  const fs::path be = tmp("be.json"), se = tmp("se.json"), ready = tmp("ready");
  const pid_t backend =
      spawn({"backend", "--rig", "sim:4", "--listen", endpoint(), "--viewer-port", "0", "--json"}, be);
  const pid_t sensors = spawn({"sensor", "--input", "sim", "--rig", "sim:4", "--backend", endpoint(), "--duration", "6",
                               "--ready-file", ready.string(), "--json"},
                              se);
  for (int i = 0; i < 1200 && !fs::exists(ready); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(fs::exists(ready)) << "the sensors never published";
  {
    Context ctx;  // unauthenticated, like anyone who can reach the port
    Publisher attacker(ctx, endpoint(), false);
    const Stamp now =
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
            .count();
    const Received future = forged("cam_00", now + 3'600'000'000'000),
                   bad_id = forged(std::string("cam_\xc3\x28\xff", 7), now);
    // PUB drops messages until its connection is up: repeat for a second (each copy is rejected again).
    for (int i = 0; i < 20; ++i) {
      attacker.send(future.topic, future.payload);
      attacker.send(bad_id.topic, bad_id.payload);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  EXPECT_EQ(wait_for(sensors, 60), 0);
  kill(backend, SIGTERM);
  ASSERT_EQ(wait_for(backend, 25), 0) << "the backend must survive and exit cleanly";
  const json b = read_json(be), s = read_json(se);
  ASSERT_TRUE(b.is_object()) << "no summary";
  ASSERT_TRUE(s.is_object());
  const json& r = b["rejected"];
  EXPECT_GE(r["stamp_ahead"].get<long>(), 1) << b.dump();
  EXPECT_GE(r["unknown_camera"].get<long>() + r["decode"].get<long>(), 1) << b.dump();
  EXPECT_EQ(b["lost"].get<long>(), 0) << "forged sequence numbers counted as loss";
  // Against the pose lists that reached the backend: a PUB drops what it sends before its subscriber's
  // subscription has arrived (the first frames of a sensor on a loaded machine), which is no attack's doing.
  long sent = 0, answered = 0, arrived = 0;
  for (const auto& x : s["sensors"]) {
    sent += x["poses_sent"].get<long>(), answered += x["feedback"].get<long>();
    arrived += b["sensors"].value(x["id"].get<std::string>(), json::object()).value("poses", 0L);
  }
  EXPECT_GT(sent, 40);
  EXPECT_GE(arrived, sent / 2) << b.dump();
  EXPECT_GE(answered, arrived * 9 / 10) << s.dump() << b.dump();
  for (const auto& f : {be, se, ready}) fs::remove(f);
}

}  // namespace
}  // namespace edgescene::net
