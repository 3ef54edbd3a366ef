// What the backend does with hostile or broken messages: stamps bounded against its clock and each
// stream's own offset (a far-future pose list is rejected and counted, fusion goes on), every rejection
// counted by reason, forged sequence numbers kept out of `lost`/`restarts`, and with CURVE a key bound to
// the camera ids it may publish as.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "net/backend_service.hpp"
#include "net/codec.hpp"
#include "net/stamp_gate.hpp"
#include "net/transport.hpp"
#include "net/wire_text.hpp"
#include "sim/ring_rig.hpp"
#include "test_data.hpp"

namespace edgescene::net {
namespace {

Stamp wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}
constexpr Stamp kFrame = 33'333'333;

Received pose_message(const std::string& id, Stamp stamp, std::uint64_t seq, const std::string& topic = "") {
  PoseView v;
  v.camera_id = id;
  v.stamp = stamp;
  const Bytes b = encode(v, Header{seq, 0});
  return Received{topic.empty() ? poses_topic(id) : topic, std::vector<std::uint8_t>(b.begin(), b.end()), {}};
}

TEST(StampGate, BoundsAgainstTheClockAndTheStreamsOwnOffset) {
  StampGate g;
  const Stamp now = 1'000'000'000'000'000'000;
  EXPECT_EQ(g.check("a", now + from_seconds(3600), now), StampVerdict::kTooFarAhead);
  EXPECT_EQ(g.check("a", now - from_seconds(3600), now), StampVerdict::kTooFarBehind);
  EXPECT_EQ(g.streams(), 0u) << "rejected stamps must not start a stream's estimate";
  EXPECT_EQ(g.check("a", now - from_seconds(0.01), now), StampVerdict::kAccepted);
  // 1.5 s ahead is inside the clock bound but far ahead of this stream's own clock.
  EXPECT_EQ(g.check("a", now + from_seconds(1.5), now + kFrame), StampVerdict::kJumpedAhead);
  EXPECT_NEAR(g.offset_s("a"), -0.01, 1e-9) << "a rejected stamp moved the estimate";
  // A backlog (stamps behind by seconds) is accepted: only jumps ahead are dangerous to the sync.
  EXPECT_EQ(g.check("a", now - from_seconds(5), now + 2 * kFrame), StampVerdict::kAccepted);
  EXPECT_EQ(g.check("a", now + 3 * kFrame, now + 3 * kFrame), StampVerdict::kAccepted);
  // Another stream has its own estimate.
  EXPECT_EQ(g.check("b", now + from_seconds(1.5), now), StampVerdict::kAccepted);
}

TEST(StampGate, AStreamThatStartedBehindIsNotLockedOutAndAClockStepReanchors) {
  StampGateOptions o;
  StampGate g(o);
  const Stamp now = 1'000'000'000'000'000'000;
  // Its first message came in 200 s behind (forged, or a backlog): the honest ones that follow pass.
  ASSERT_EQ(g.check("a", now - from_seconds(200), now), StampVerdict::kAccepted);
  EXPECT_EQ(g.check("a", now + kFrame - from_seconds(0.02), now + kFrame), StampVerdict::kAccepted);
  // A sensor whose clock steps 1.5 s ahead: rejected until reanchor_after agreeing stamps, then followed.
  int rejected = 0, k = 2;
  for (; k < 100; ++k)
    if (g.check("a", now + k * kFrame + from_seconds(1.5), now + k * kFrame) != StampVerdict::kAccepted)
      ++rejected;
    else
      break;
  EXPECT_EQ(rejected, o.reanchor_after - 1);
  EXPECT_EQ(g.check("a", now + (k + 1) * kFrame + from_seconds(1.5), now + (k + 1) * kFrame), StampVerdict::kAccepted);
}

TEST(WireText, EscapesEverythingButPrintableAscii) {
  EXPECT_EQ(escaped("cam_00"), "cam_00");
  EXPECT_EQ(escaped(std::string("c\xff\n\\", 4)), "c\\xff\\x0a\\x5c");
  EXPECT_EQ(escaped(std::string(100, 'x'), 8), "xxxxxxxx...");
}

// Honest sensors: 4 cameras × `frames` pose lists at 30 Hz, stamped a little behind the wall clock.
long feed_honest(BackendService& s, const Rig& rig, int frames, Stamp t0, int forge_at,
                 const std::vector<Received>& forged) {
  for (int k = 0; k < frames; ++k) {
    if (k == forge_at)
      for (const Received& f : forged) s.handle(f);
    for (const Camera& c : rig.cameras) s.handle(pose_message(c.id, t0 + k * kFrame, static_cast<std::uint64_t>(k)));
  }
  return s.fused_frames();
}

TEST(BackendWire, OneFarFuturePoseListIsRejectedAndCountedAndFusionGoesOn) {
  const Rig rig = sim::make_ceiling_ring_rig(4);
  // 200 frames = 6.7 s of stamps fed in a fraction of that: the clock bound is widened to hold them; the
  // stream's own clock (its offset estimate) still bounds each jump.
  BackendServiceOptions o;
  o.stamps.max_lead_s = 30;
  const Stamp t0 = wall_ns();
  long honest = 0;
  {
    BackendNode node(rig);
    BackendService s(node, nullptr, o);
    honest = feed_honest(s, rig, 200, t0, -1, {});
    EXPECT_EQ(s.rejections().total(), 0);
  }
  ASSERT_GT(honest, 150);
  BackendNode node(rig);
  BackendService s(node, nullptr, o);
  const std::string& id = rig.cameras[0].id;
  std::vector<Received> forged{
      pose_message(id, wall_ns() + from_seconds(3600), 1'000'000'000),  // an hour ahead, a sequence jump
      pose_message(id, t0 + 10 * kFrame + from_seconds(1.5), 7),  // inside the clock bound, ahead of its own clock
      pose_message(std::string("cam_\xff\xfe", 6), t0 + 10 * kFrame, 1),      // not UTF-8, not in the rig
      pose_message("cam_99", t0 + 10 * kFrame, 1),                            // not in the rig
      pose_message(rig.cameras[1].id, t0 + 10 * kFrame, 1, poses_topic(id)),  // cam 1 on cam 0's topic
  };
  map::MapUpdate update;
  update.stamp = t0;
  const Bytes mb = encode(update, Header{0, 0});
  forged.push_back(Received{poses_topic(id), std::vector<std::uint8_t>(mb.begin(), mb.end()), {}});  // a map on poses/
  forged.push_back(Received{poses_topic(id), {1, 2, 3}, {}});                                        // not a message
  const long fused = feed_honest(s, rig, 200, t0, 10, forged);
  EXPECT_GE(fused, honest * 9 / 10) << "honest frame sets fused: " << fused << " of " << honest;
  const Rejections r = s.rejections();
  EXPECT_EQ(r.stamp_ahead, 2);
  EXPECT_GE(r.unknown_camera, 1);
  EXPECT_EQ(r.wrong_topic, 2);
  EXPECT_EQ(r.unknown_camera + r.decode, 3) << "the non-UTF-8 id may be refused at decode or as not in the rig";
  EXPECT_EQ(r.total(), 7);
  EXPECT_EQ(s.receiver_stats().lost, 0) << "a rejected message moved the sequence state";
  EXPECT_EQ(s.receiver_stats().restarts, 0);
  EXPECT_EQ(s.sensors().size(), rig.size()) << "rejected ids must not create sensors";
}

TEST(BackendWire, AnAcceptedSequenceJumpIsNotCountedAsLoss) {
  const Rig rig = sim::make_ceiling_ring_rig(1);
  BackendNode node(rig);
  BackendService s(node, nullptr);
  const Stamp t0 = wall_ns() - from_seconds(1);
  s.handle(pose_message(rig.cameras[0].id, t0, 0));
  s.handle(pose_message(rig.cameras[0].id, t0 + kFrame, 3));  // two lost
  s.handle(pose_message(rig.cameras[0].id, t0 + 2 * kFrame, 3 + kMaxSequenceGap + 10));
  EXPECT_EQ(s.receiver_stats().lost, 2);
  EXPECT_EQ(s.receiver_stats().seq_jumps, 1);
}

TEST(AuthorisedFile, ReadsKeyFilesAndKeyIdLines) {
  const CurveKeys a = make_curve_keys(), b = make_curve_keys();
  const auto dir = ::edgescene::test::binary_dir();
  const auto pair = dir / ("auth_pair_" + std::to_string(getpid()));
  const auto list = dir / ("auth_list_" + std::to_string(getpid()));
  std::ofstream(pair) << a.public_key << '\n' << a.secret_key << '\n';
  std::ofstream(list) << "# sensors\n" << a.public_key << " cam_00,cam_01\n\n" << b.public_key << "\n";
  const auto kp = read_authorised_file(pair.string());
  ASSERT_EQ(kp.size(), 1u);
  EXPECT_EQ(kp[0].public_key, a.public_key);
  EXPECT_TRUE(kp[0].camera_ids.empty());
  const auto kl = read_authorised_file(list.string());
  ASSERT_EQ(kl.size(), 2u);
  EXPECT_EQ(kl[0].camera_ids, (std::vector<std::string>{"cam_00", "cam_01"}));
  EXPECT_TRUE(kl[1].camera_ids.empty());
  std::ofstream(list) << "not-a-key cam_00\n";
  EXPECT_THROW(read_authorised_file(list.string()), std::runtime_error);
  std::filesystem::remove(pair);
  std::filesystem::remove(list);
}

std::string endpoint(int offset) {
  return "tcp://127.0.0.1:" + std::to_string(25100 + 2 * offset + (getpid() % 50) * 8);
}

TEST(BackendWire, CurveKeyMayPublishOnlyAsItsBoundCameraIds) {
  const CurveKeys server = make_curve_keys(), sensor0 = make_curve_keys(), sensor1 = make_curve_keys();
  const Rig rig = sim::make_ceiling_ring_rig(2);
  BackendNode node(rig);
  Context ctx;
  ctx.authorise({sensor0.public_key, sensor1.public_key});
  BackendServiceOptions o;
  o.listen = endpoint(0);
  o.sockets.curve = CurveOptions{CurveOptions::Role::kServer, server, ""};
  o.camera_ids_by_key = {{sensor0.public_key, {rig.cameras[0].id}}, {sensor1.public_key, {rig.cameras[1].id}}};
  BackendService service(node, &ctx, o);
  Context sensor_ctx;
  SocketOptions so;
  so.curve = CurveOptions{CurveOptions::Role::kClient, sensor1, server.public_key};
  Publisher pub(sensor_ctx, endpoint(0), false, so);
  // sensor1's key publishes as camera 0 (impersonation) and as camera 1 (its own), until both are seen.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  std::uint64_t seq = 0;
  while ((service.rejections().unauthorised_camera == 0 || service.sensors().empty()) &&
         std::chrono::steady_clock::now() < deadline) {
    const Stamp t = wall_ns();
    for (const Camera& c : rig.cameras) {
      const Received m = pose_message(c.id, t, seq);
      pub.send(m.topic, m.payload);
    }
    ++seq;
    while (service.poll(10)) {
    }
  }
  EXPECT_GE(service.rejections().unauthorised_camera, 1);
  ASSERT_EQ(service.sensors().size(), 1u) << "the impersonated camera got through";
  EXPECT_EQ(service.sensors().begin()->first, rig.cameras[1].id);
  EXPECT_GE(ctx.zap_accepted(), 1);
}

}  // namespace
}  // namespace edgescene::net
