#include <opencv2/videoio.hpp>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "core/system_clock.hpp"
#include "io/frame_source_kinds.hpp"
#include "io/reconnect_backoff.hpp"

namespace edgescene::io {
namespace {

double steady_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

/// The capture side: opens, reads and reopens the stream; owned by the capture thread after start.
class StreamReader {
 public:
  StreamReader(std::string input, const LiveCaptureOptions& o, const std::atomic<bool>& quit)
      : input_(std::move(input)), o_(o), backoff_(o), quit_(quit) {}

  bool stopped() const { return quit_ || (o_.stop && o_.stop->load()); }

  /// The first opening, within first_open_timeout_s; throws naming the input.
  void open_first() {
    const double t0 = steady_s();
    while (!open()) {
      if (stopped()) throw std::runtime_error(input_ + ": stopped before the stream opened");
      if (steady_s() - t0 >= o_.first_open_timeout_s)
        throw std::runtime_error("cannot open live input " + input_ + " (no frame within " +
                                 std::to_string(int(o_.first_open_timeout_s)) + " s)");
      sleep(backoff_.next_wait());
    }
    backoff_.reset();
    last_frame_s_ = steady_s();  // a drop before the first frame counts from the opening
  }

  /// The next frame read (reconnecting as needed), or false once stopped or given up (*error says why).
  bool read(cv::Mat& bgr, Stamp* stamp, SourceStats& stats, std::mutex& m, std::string* error) {
    while (!stopped()) {
      if (cap_.isOpened() && cap_.read(bgr) && !bgr.empty()) {
        *stamp = system_clock_ns();  // at capture: the stream has no clock we can trust
        const double now = steady_s();
        if (dropped_at_ >= 0) {
          {
            std::lock_guard lock(m);
            count_gap(stats, now - last_frame_s_);
          }
          if (o_.log) std::fprintf(stderr, "%s: stream back after %.2f s\n", input_.c_str(), now - last_frame_s_);
          dropped_at_ = -1;
          backoff_.reset();
        }
        last_frame_s_ = now;
        return true;
      }
      if (!reconnect(error)) return false;
    }
    return false;
  }

 private:
  std::string input_;
  LiveCaptureOptions o_;
  ReconnectBackoff backoff_;
  const std::atomic<bool>& quit_;
  cv::VideoCapture cap_;
  double last_frame_s_ = 0, dropped_at_ = -1;  // steady s; dropped_at_ < 0: streaming
  int attempts_ = 0;

  void sleep(double s) {  // in short steps, so a stop request is seen
    const double end = steady_s() + s;
    while (!stopped() && steady_s() < end) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }

  bool open() {
    cap_.release();
    const std::vector<int> params{cv::CAP_PROP_OPEN_TIMEOUT_MSEC, o_.open_timeout_ms, cv::CAP_PROP_READ_TIMEOUT_MSEC,
                                  o_.read_timeout_ms};
    try {
      if (input_.rfind("/dev/video", 0) == 0) return cap_.open(input_, cv::CAP_V4L2) && cap_.isOpened();
      return cap_.open(input_, cv::CAP_FFMPEG, params) && cap_.isOpened();
    } catch (const cv::Exception&) {
      return false;  // a backend that throws on a bad stream is one failed attempt, not a crash
    }
  }

  /// After a failed read: waits and reopens until the stream opens (true) or the bound passed (false).
  bool reconnect(std::string* error) {
    if (dropped_at_ < 0) {
      dropped_at_ = steady_s();
      attempts_ = 0;
      if (o_.log) std::fprintf(stderr, "%s: stream lost, reconnecting\n", input_.c_str());
    }
    cap_.release();
    while (!stopped()) {
      if (o_.max_reconnect_s > 0 && steady_s() - dropped_at_ >= o_.max_reconnect_s) {
        *error =
            input_ + ": no stream for " + std::to_string(int(o_.max_reconnect_s)) + " s (--max-reconnect-s), giving up";
        return false;
      }
      const double wait = backoff_.next_wait();
      if (o_.log) std::fprintf(stderr, "%s: attempt %d in %.2f s\n", input_.c_str(), ++attempts_, wait);
      sleep(wait);
      if (!stopped() && open()) return true;  // the next read decides whether it is really back
    }
    return false;
  }
};

class LiveCaptureSource final : public FrameSource {
 public:
  LiveCaptureSource(std::string input, const FrameSourceOptions& o)
      : input_(std::move(input)), reader_(input_, o.live, quit_) {
    limit_ = o.max_frames;
    reader_.open_first();
    thread_ = std::thread([this] { capture(); });
  }
  ~LiveCaptureSource() override {
    quit_ = true;
    if (thread_.joinable()) thread_.join();  // at most one read / open timeout
  }

  bool live() const override { return true; }
  SourceStats stats() const override {
    std::lock_guard lock(m_);
    return stats_;
  }

  std::optional<SourceFrame> next() override {
    std::unique_lock lock(m_);
    if (limit_ > 0 && stats_.frames >= limit_) return std::nullopt;
    ready_.wait(lock, [this] { return fresh_ || ended_; });
    if (!fresh_) {
      error_ = reader_error_;
      return std::nullopt;
    }
    fresh_ = false;
    ++stats_.frames;
    // The copy out of the capture buffer happens under the lock: the next capture writes a new Mat.
    return SourceFrame{rgb_from_bgr(latest_.data, latest_.cols, latest_.rows, latest_.step),
                       {},
                       latest_stamp_,
                       input_ + "#" + std::to_string(stats_.frames - 1),
                       std::nullopt};
  }

 private:
  std::string input_;
  std::atomic<bool> quit_{false};
  StreamReader reader_;
  long limit_ = 0;
  mutable std::mutex m_;
  std::condition_variable ready_;
  cv::Mat latest_;
  Stamp latest_stamp_ = 0;
  bool fresh_ = false, ended_ = false;
  std::string reader_error_;
  std::thread thread_;

  void capture() {
    cv::Mat bgr;
    Stamp stamp = 0;
    std::string error;
    while (reader_.read(bgr, &stamp, stats_, m_, &error)) {
      std::lock_guard lock(m_);
      stats_.dropped_frames += fresh_;  // the consumer did not take the previous one
      std::swap(latest_, bgr);
      latest_stamp_ = stamp;
      fresh_ = true;
      ready_.notify_one();
    }
    std::lock_guard lock(m_);
    reader_error_ = error;
    ended_ = true;
    ready_.notify_one();
  }
};

}  // namespace

std::unique_ptr<FrameSource> open_live_capture(const std::string& input, const FrameSourceOptions& o) {
  return std::make_unique<LiveCaptureSource>(input, o);
}

}  // namespace edgescene::io
