// ZeroMQ transport on loopback: delivery with topics, sequence gaps, HWM drop counting, CURVE refusal.
// Every receive has a timeout; ports are picked per test to run in parallel with other suites.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>
#include <unistd.h>

#include "net/channel.hpp"
#include "net/transport.hpp"

namespace edgescene::net {
namespace {

// Ports in a range the other suites do not use; each test its own.
// Fixed test ports lie below Linux's ephemeral range (32768–60999): a port in it can be taken by another
// test's outgoing connection at any moment ("Address already in use" under ctest -j2, seen once).
std::string endpoint(int offset) {
  return "tcp://127.0.0.1:" + std::to_string(21100 + 2 * offset + (getpid() % 50) * 40);
}

// PUB/SUB subscriptions propagate asynchronously: send until the first message arrives.
bool await_link(Publisher& pub, Subscriber& sub, const std::string& topic) {
  const std::vector<std::uint8_t> ping{1};
  for (int i = 0; i < 100; ++i) {
    pub.send(topic, ping);
    if (sub.receive(20)) return true;
  }
  return false;
}

TEST(Transport, TopicsArePrefixFilteredAndFeedbackTopicsDoNotCollide) {
  Context ctx;
  Publisher pub(ctx, endpoint(0), true);
  Subscriber sub(ctx, endpoint(0), false);
  sub.subscribe(feedback_topic("cam_1"));
  ASSERT_TRUE(await_link(pub, sub, feedback_topic("cam_1")));
  while (sub.receive(10)) {
  }
  const std::vector<std::uint8_t> a{7, 8}, b{9};
  pub.send(feedback_topic("cam_10"), b);  // prefix "feedback/cam_1" but not "feedback/cam_1/"
  pub.send(feedback_topic("cam_1"), a);
  auto r = sub.receive(1000);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->topic, "feedback/cam_1/");
  EXPECT_EQ(r->payload, a);
  EXPECT_FALSE(sub.receive(50));
}

TEST(Transport, ChannelCountsGapsAndRestartsNotLoss) {
  Context ctx;
  Subscriber sub(ctx, endpoint(1), true);
  sub.subscribe("poses/");
  MessageReceiver rx(&sub);
  PoseView v;
  v.camera_id = "cam_00";
  {
    Publisher pub(ctx, endpoint(1), false);
    MessageSender tx(pub);
    for (int i = 0; i < 200 && !rx.receive(20); ++i) tx.send(poses_topic("cam_00"), v, 0);
    for (int i = 0; i < 50; ++i) tx.send(poses_topic("cam_00"), v, i);
    for (int i = 0; i < 50; ++i) ASSERT_TRUE(rx.receive(1000)) << i;
    EXPECT_EQ(rx.stats().lost, 0);
  }
  // A "restarted" publisher numbers from 0 again: counted as a restart.
  Publisher pub2(ctx, endpoint(1), false);
  MessageSender tx2(pub2);
  std::optional<Incoming> got;
  for (int i = 0; i < 200 && !got; ++i) {
    tx2.send(poses_topic("cam_00"), v, 0);
    got = rx.receive(20);
  }
  ASSERT_TRUE(got);
  EXPECT_EQ(rx.stats().restarts, 1);
  EXPECT_EQ(rx.stats().lost, 0);
  // Garbage on a subscribed topic is counted as bad and skipped.
  const std::vector<std::uint8_t> junk(64, 0xAB);
  pub2.send("poses/cam_00", junk);
  tx2.send(poses_topic("cam_00"), v, 1);
  EXPECT_TRUE(rx.receive(1000));
  EXPECT_EQ(rx.stats().bad, 1);
  EXPECT_FALSE(rx.stats().last_error.empty());
}

TEST(Transport, PublisherCountsDropsAtTheHighWaterMark) {
  Context ctx;
  SocketOptions small;
  small.hwm = 10;
  Publisher pub(ctx, endpoint(2), true, small);
  Subscriber sub(ctx, endpoint(2), false, small);
  sub.subscribe("");
  ASSERT_TRUE(await_link(pub, sub, "x"));
  // The subscriber does not read: queues fill (both HWMs plus the kernel's TCP buffers), then sends fail.
  const std::vector<std::uint8_t> big(64 * 1024, 1);
  long refused = 0;
  for (int i = 0; i < 5000 && refused == 0; ++i)
    if (!pub.send("x", big)) ++refused;
  EXPECT_GT(refused, 0);
  EXPECT_EQ(pub.dropped(), refused);
}

TEST(Transport, CurveRefusesUnauthorisedSensorAndAdmitsAuthorisedOne) {
  const CurveKeys server = make_curve_keys(), good = make_curve_keys(), bad = make_curve_keys();
  Context backend_ctx;
  backend_ctx.authorise({good.public_key});
  SocketOptions so;
  so.curve = CurveOptions{CurveOptions::Role::kServer, server, ""};
  Subscriber sub(backend_ctx, endpoint(3), true, so);
  sub.subscribe("");

  Context sensor_ctx;
  SocketOptions bad_o, good_o;
  bad_o.curve = CurveOptions{CurveOptions::Role::kClient, bad, server.public_key};
  good_o.curve = CurveOptions{CurveOptions::Role::kClient, good, server.public_key};
  Publisher intruder(sensor_ctx, endpoint(3), false, bad_o);
  const std::vector<std::uint8_t> evil{6, 6, 6};
  // Event-driven: the CURVE handshake takes long on a loaded machine, so wait for the refusal itself
  // (bounded generously) instead of a fixed number of sends.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  for (int i = 0; i < 20 || (backend_ctx.zap_refused() < 1 && std::chrono::steady_clock::now() < deadline); ++i) {
    intruder.send("poses/intruder", evil);
    EXPECT_FALSE(sub.receive(20));
  }
  EXPECT_GE(backend_ctx.zap_refused(), 1);

  Publisher sensor(sensor_ctx, endpoint(3), false, good_o);
  const std::vector<std::uint8_t> hello{1, 2, 3};
  std::optional<Received> r;
  for (int i = 0; !r && (i < 100 || std::chrono::steady_clock::now() < deadline); ++i) {
    sensor.send("poses/cam_00", hello);
    intruder.send("poses/intruder", evil);
    r = sub.receive(20);
  }
  ASSERT_TRUE(r);
  EXPECT_EQ(r->topic, "poses/cam_00");
  EXPECT_GE(backend_ctx.zap_accepted(), 1);
  while (auto more = sub.receive(20)) EXPECT_EQ(more->topic, "poses/cam_00");  // never the intruder's
}

TEST(Transport, EndpointHelpers) {
  EXPECT_EQ(next_port("tcp://10.0.0.2:5555"), "tcp://10.0.0.2:5556");
  EXPECT_EQ(connectable("tcp://*:5555"), "tcp://127.0.0.1:5555");
  EXPECT_THROW(next_port("ipc:///tmp/x"), std::invalid_argument);
  Context ctx;
  Publisher a(ctx, endpoint(4), true);
  EXPECT_THROW(Publisher(ctx, endpoint(4), true), std::runtime_error);  // port taken: clear error
}

}  // namespace
}  // namespace edgescene::net
