// Live input: a stream served on loopback by ffmpeg is read, stamped at capture, and reopened with
// backoff after its server is killed and restarted; the gap is counted. Run with --gtest_repeat.
#include <fcntl.h>
#include <gtest/gtest.h>

#include <memory>

#include "core/system_clock.hpp"
#include "io/frame_source.hpp"
#include "io/reconnect_backoff.hpp"
#include "loopback_stream_server.hpp"
#include "sensor/model_files.hpp"
#include "test_data.hpp"

#include <nlohmann/json.hpp>

namespace edgescene::io {
namespace {

const std::filesystem::path kVideo = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";

#define REQUIRE_FFMPEG_AND_VIDEO()                                                        \
  if (!::edgescene::test::have_ffmpeg() || !std::filesystem::exists(kVideo)) {            \
    if (::edgescene::test::in_ci()) FAIL() << "ffmpeg or " << kVideo << " missing in CI"; \
    GTEST_SKIP() << "needs ffmpeg and opencv-doc's vtest.avi";                            \
  }

TEST(ReconnectBackoff, DoublesFromTheInitialWaitUpToTheMaximumAndRestartsAfterReset) {
  LiveCaptureOptions o;  // defaults: 0.25 s doubling to 5 s
  ReconnectBackoff b(o);
  const double expected[] = {0.25, 0.5, 1, 2, 4, 5, 5};
  for (double e : expected) EXPECT_DOUBLE_EQ(b.next_wait(), e);
  b.reset();
  EXPECT_DOUBLE_EQ(b.next_wait(), 0.25);
  SourceStats s;
  count_gap(s, 1.5), count_gap(s, 0.5);
  EXPECT_EQ(s.reconnects, 2);
  EXPECT_DOUBLE_EQ(s.gap_total_s, 2.0);
  EXPECT_DOUBLE_EQ(s.gap_max_s, 1.5);
}

TEST(LiveInput, SchemesAndDevicesAreLiveFilesAreNot) {
  EXPECT_TRUE(is_live_input("/dev/video0"));
  EXPECT_TRUE(is_live_input("rtsp://127.0.0.1:8554/cam"));
  EXPECT_TRUE(is_live_input("http://127.0.0.1:8080/"));
  EXPECT_TRUE(is_live_input("udp://127.0.0.1:5000"));
  EXPECT_FALSE(is_live_input("videos/cam01.mp4"));
  EXPECT_FALSE(is_live_input("/data/video.avi"));
}

TEST(LiveInput, AnUnservedAddressFailsWithItsNameWithinTheOpenTimeout) {
  FrameSourceOptions o;
  o.live.first_open_timeout_s = 1;
  o.live.open_timeout_ms = 1000;
  o.live.log = false;
  const std::string url = "http://127.0.0.1:" + std::to_string(test::free_loopback_port()) + "/";
  try {
    open_frame_source({url}, o);
    FAIL() << "opened an address nothing serves";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(url), std::string::npos) << e.what();
  }
}

TEST(LiveInput, StreamIsReadThenReconnectedAfterItsServerIsKilledAndRestarted) {
  REQUIRE_FFMPEG_AND_VIDEO();
  const int port = test::free_loopback_port();
  ASSERT_GT(port, 0);
  auto server = std::make_unique<test::LoopbackStreamServer>(kVideo, port);
  ASSERT_TRUE(server->running());
  FrameSourceOptions o;
  o.live.backoff_initial_s = 0.1;
  o.live.backoff_max_s = 1;
  o.live.max_reconnect_s = 30;       // bounds the test if the restart never comes back
  o.live.first_open_timeout_s = 30;  // ffmpeg needs a moment to listen on a loaded machine
  o.live.read_timeout_ms = 3000;
  o.live.log = false;
  std::unique_ptr<FrameSource> src = open_frame_source({server->url()}, o);
  ASSERT_TRUE(src->live());
  Stamp last = 0;
  const Stamp before = system_clock_ns();
  for (int i = 0; i < 15; ++i) {
    auto f = src->next();
    ASSERT_TRUE(f) << "frame " << i << ": " << src->error();
    EXPECT_EQ(f->rgb.width, 768);
    EXPECT_EQ(f->rgb.height, 576);
    EXPECT_GT(f->stamp, last);  // capture stamps on the system clock, increasing
    EXPECT_GE(f->stamp, before - 1'000'000'000);
    last = f->stamp;
  }
  EXPECT_EQ(src->stats().reconnects, 0);
  server->stop();  // the stream drops mid-way
  server = std::make_unique<test::LoopbackStreamServer>(kVideo, port);
  ASSERT_TRUE(server->running());
  // Frames still in the socket's buffer come first; then the drop, the reconnect and the new stream.
  long after_reconnect = 0;
  for (int i = 0; i < 5000 && after_reconnect < 10; ++i) {
    auto f = src->next();
    ASSERT_TRUE(f) << "stream not back: " << src->error();
    EXPECT_GT(f->stamp, last);
    last = f->stamp;
    after_reconnect += src->stats().reconnects > 0;
  }
  const SourceStats& s = src->stats();
  EXPECT_EQ(s.reconnects, 1);
  EXPECT_GT(s.gap_total_s, 0);
  EXPECT_DOUBLE_EQ(s.gap_max_s, s.gap_total_s);
  EXPECT_EQ(after_reconnect, 10);
  EXPECT_TRUE(src->error().empty());
}

TEST(LiveInput, GivesUpWithAClearErrorOnceTheDropOutlastsTheBound) {
  REQUIRE_FFMPEG_AND_VIDEO();
  const int port = test::free_loopback_port();
  auto server = std::make_unique<test::LoopbackStreamServer>(kVideo, port);
  FrameSourceOptions o;
  o.live.backoff_initial_s = 0.1;
  o.live.backoff_max_s = 0.2;
  o.live.max_reconnect_s = 1;
  o.live.first_open_timeout_s = 30;
  o.live.read_timeout_ms = 2000;
  o.live.open_timeout_ms = 1000;
  o.live.log = false;
  std::unique_ptr<FrameSource> src = open_frame_source({server->url()}, o);
  ASSERT_TRUE(src->next());
  server->stop();  // and never back
  long frames = 1;
  while (src->next() && frames < 5000) ++frames;  // the buffered rest, then nothing
  EXPECT_LT(frames, 5000);
  EXPECT_NE(src->error().find("giving up"), std::string::npos) << src->error();
  EXPECT_EQ(src->stats().reconnects, 0);
}

TEST(LiveInput, SensorCommandOnAServedStreamReportsItsCounters) {
  REQUIRE_FFMPEG_AND_VIDEO();
  ES_REQUIRE_FILE(det_model, test::model_path("centernet"));
  ES_REQUIRE_FILE(pose_model, test::model_path("movenet-lightning"));
  test::LoopbackStreamServer server(kVideo, test::free_loopback_port());
  const auto r = test::run_cli("sensor --input " + server.url() + " --frames 3 --max-reconnect-s 20 --json");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out, nullptr, false);
  ASSERT_TRUE(j.is_object()) << r.out;
  EXPECT_EQ(j["frames"].get<long>(), 3);
  EXPECT_EQ(j["reconnects"].get<long>(), 0);
  EXPECT_DOUBLE_EQ(j["gap_s"]["total"].get<double>(), 0);
  EXPECT_GE(j["dropped_frames"].get<long>(), 0);
  EXPECT_FALSE(j.contains("error"));
  ASSERT_EQ(j["poses"].size(), 3u);
  EXPECT_LT(j["poses"][0]["stamp"].get<Stamp>(), j["poses"][2]["stamp"].get<Stamp>());
}

TEST(LiveInput, SensorCommandOnAnUnservedAddressFailsWithOneLine) {
  const auto r =
      test::run_cli("sensor --input http://127.0.0.1:" + std::to_string(test::free_loopback_port()) + "/ --json");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("cannot open live input"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

}  // namespace
}  // namespace edgescene::io
