#include <opencv2/videoio.hpp>

#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <thread>

#include "io/frame_source_kinds.hpp"
#include "io/reconnect_backoff.hpp"

namespace edgescene::io {
namespace {

double steady_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

class LiveCaptureSource final : public FrameSource {
 public:
  LiveCaptureSource(std::string input, const FrameSourceOptions& o) : input_(std::move(input)), o_(o.live), backoff_(o.live) {
    limit_ = o.max_frames;
    // The first frame must come within first_open_timeout_s: a wrong address fails here, clearly.
    const double t0 = steady_s();
    for (;;) {
      if (open()) break;
      if (stopped()) throw std::runtime_error(input_ + ": stopped before the stream opened");
      if (steady_s() - t0 >= o_.first_open_timeout_s)
        throw std::runtime_error("cannot open live input " + input_ + " (no frame within " +
                                 std::to_string(int(o_.first_open_timeout_s)) + " s)");
      sleep(backoff_.next_wait());
    }
    backoff_.reset();
    last_frame_s_ = steady_s();  // a drop before the first frame counts from the opening
  }

  bool live() const override { return true; }

  std::optional<SourceFrame> next() override {
    if (limit_ > 0 && stats_.frames >= limit_) return std::nullopt;
    cv::Mat bgr;
    while (!stopped()) {
      if (cap_.isOpened() && cap_.read(bgr) && !bgr.empty()) {
        const Stamp stamp = system_now_ns();  // at capture: the stream has no clock we can trust
        const double now = steady_s();
        if (dropped_at_ >= 0) {
          count_gap(stats_, now - last_frame_s_);
          if (o_.log) std::fprintf(stderr, "%s: stream back after %.2f s (reconnect %ld)\n", input_.c_str(), now - last_frame_s_, stats_.reconnects);
          dropped_at_ = -1;
          backoff_.reset();
        }
        last_frame_s_ = now;
        ++stats_.frames;
        return SourceFrame{rgb_from_bgr(bgr.data, bgr.cols, bgr.rows, bgr.step), {}, stamp,
                           input_ + "#" + std::to_string(stats_.frames - 1), std::nullopt};
      }
      if (!reconnect()) return std::nullopt;
    }
    return std::nullopt;
  }

 private:
  std::string input_;
  LiveCaptureOptions o_;
  ReconnectBackoff backoff_;
  cv::VideoCapture cap_;
  long limit_ = 0;
  double last_frame_s_ = 0, dropped_at_ = -1;  // steady s; dropped_at_ < 0: streaming
  int attempts_ = 0;

  bool stopped() const { return o_.stop && o_.stop->load(); }
  void sleep(double s) {  // in short steps, so a stop request is seen
    const double end = steady_s() + s;
    while (!stopped() && steady_s() < end) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }

  bool open() {
    cap_.release();
    const bool device = input_.rfind("/dev/video", 0) == 0;
    const std::vector<int> params{cv::CAP_PROP_OPEN_TIMEOUT_MSEC, o_.open_timeout_ms, cv::CAP_PROP_READ_TIMEOUT_MSEC, o_.read_timeout_ms};
    try {
      if (device) return cap_.open(input_, cv::CAP_V4L2) && cap_.isOpened();
      return cap_.open(input_, cv::CAP_FFMPEG, params) && cap_.isOpened();
    } catch (const cv::Exception&) {
      return false;  // a backend that throws on a bad stream is one failed attempt, not a crash
    }
  }

  /// After a failed read: waits and reopens until the stream is back (true) or the bound passed (false).
  bool reconnect() {
    const double now = steady_s();
    if (dropped_at_ < 0) {
      dropped_at_ = now;
      attempts_ = 0;
      if (o_.log) std::fprintf(stderr, "%s: stream lost after frame %ld, reconnecting\n", input_.c_str(), stats_.frames);
    }
    cap_.release();
    while (!stopped()) {
      if (o_.max_reconnect_s > 0 && steady_s() - dropped_at_ >= o_.max_reconnect_s) {
        error_ = input_ + ": no stream for " + std::to_string(int(o_.max_reconnect_s)) + " s (--max-reconnect-s), giving up";
        return false;
      }
      const double wait = backoff_.next_wait();
      if (o_.log) std::fprintf(stderr, "%s: attempt %d in %.2f s\n", input_.c_str(), ++attempts_, wait);
      sleep(wait);
      if (!stopped() && open()) return true;  // the frame read decides whether it is really back
    }
    return false;
  }
};

}  // namespace

std::unique_ptr<FrameSource> open_live_capture(const std::string& input, const FrameSourceOptions& o) {
  return std::make_unique<LiveCaptureSource>(input, o);
}

}  // namespace edgescene::io
