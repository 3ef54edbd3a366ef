#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "io/frame_source_kinds.hpp"

namespace edgescene::io {
namespace {

namespace fs = std::filesystem;

class VideoFileSource final : public FrameSource {
 public:
  VideoFileSource(const fs::path& video, const FrameSourceOptions& o) : path_(video.string()), playback_(o.playback) {
    if (!fs::exists(video)) throw std::runtime_error("cannot open input (no such file): " + path_);
    if (!cap_.open(path_) || !cap_.isOpened())
      throw std::runtime_error("cannot open input (not an image, video, RGB-D folder or stream): " + path_);
    const double fps = cap_.get(cv::CAP_PROP_FPS);
    fps_ = fps > 0 && std::isfinite(fps) ? fps : 30;  // containers without a rate: the common camera rate
    limit_ = o.max_frames > 0 ? o.max_frames : 100;
    if (!(playback_.speed > 0)) throw std::runtime_error("playback speed must be > 0");
    cv::Mat m;
    for (int i = 0; i < o.skip; ++i, ++index_)
      if (!cap_.grab()) throw std::runtime_error(path_ + ": --skip " + std::to_string(o.skip) + " is past the video's end");
  }

  bool wall_clock_stamps() const override { return playback_.paced; }

  std::optional<SourceFrame> next() override {
    if (played_ >= limit_) return std::nullopt;
    cv::Mat bgr;
    if (!cap_.read(bgr) || bgr.empty()) {
      if (played_ == 0) throw std::runtime_error("cannot read a frame of " + path_ + " (corrupt or empty video)");
      return std::nullopt;
    }
    SourceFrame f{rgb_from_bgr(bgr.data, bgr.cols, bgr.rows, bgr.step), {}, 0, path_ + "#" + std::to_string(index_), std::nullopt};
    const double t = double(played_) / fps_;  // video time from the first frame played
    if (playback_.paced) {
      if (played_ == 0 && playback_.start_at_ns == 0) playback_.start_at_ns = system_now_ns();
      f.stamp = playback_.start_at_ns + from_seconds(t / playback_.speed);
      const Stamp now = system_now_ns();
      if (now < f.stamp) std::this_thread::sleep_for(std::chrono::nanoseconds(f.stamp - now));
      const double lag = to_seconds(now - f.stamp);
      stats_.max_lag_s = std::max(stats_.max_lag_s, lag);
      if (lag > 1 / (fps_ * playback_.speed)) ++stats_.late_frames;
    } else {
      f.stamp = from_seconds(t);
    }
    ++played_, ++index_, ++stats_.frames;
    return f;
  }

 private:
  std::string path_;
  PlaybackOptions playback_;
  cv::VideoCapture cap_;
  double fps_ = 30;
  int limit_ = 100, played_ = 0, index_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> open_video_file(const fs::path& video, const FrameSourceOptions& o) {
  return std::make_unique<VideoFileSource>(video, o);
}

}  // namespace edgescene::io
