#include <algorithm>
#include <stdexcept>
#include <thread>

#include "core/system_clock.hpp"
#include "io/frame_source_kinds.hpp"
#include "io/video_reader.hpp"

namespace edgescene::io {
namespace {

namespace fs = std::filesystem;

// A recorded video as a sensor's input: VideoReader's frames (the same decoding and frame times as
// `mocap`), from --skip on, at most max_frames, optionally paced to the recording's rate.
class VideoFileSource final : public FrameSource {
 public:
  VideoFileSource(const fs::path& video, const FrameSourceOptions& o)
      : path_(video.string()), playback_(o.playback), reader_(video) {
    limit_ = o.max_frames > 0 ? o.max_frames : 100;
    if (!(playback_.speed > 0)) throw std::runtime_error("playback speed must be > 0");
    for (int i = 0; i < o.skip; ++i)
      if (!reader_.skip())
        throw std::runtime_error(path_ + ": --skip " + std::to_string(o.skip) + " is past the video's end");
  }

  bool wall_clock_stamps() const override { return playback_.paced; }

  std::optional<SourceFrame> next() override {
    if (played_ >= limit_) return std::nullopt;
    VideoFrame frame;
    const long index = reader_.frames_read();
    if (!reader_.read(frame)) {
      if (played_ == 0) throw std::runtime_error("cannot read a frame of " + path_ + " (corrupt or empty video)");
      return std::nullopt;
    }
    if (played_ == 0) first_stamp_ = frame.stamp;
    SourceFrame f{std::move(frame.rgb), {}, 0, path_ + "#" + std::to_string(index), std::nullopt};
    const Stamp video_time = frame.stamp - first_stamp_;  // from the first frame played
    f.stamp = playback_.paced ? paced_stamp(video_time) : video_time;
    ++played_, ++stats_.frames;
    return f;
  }

 private:
  // start time + video time / speed; waits until then, and counts frames handed out late.
  Stamp paced_stamp(Stamp video_time) {
    if (played_ == 0 && playback_.start_at_ns == 0) playback_.start_at_ns = system_clock_ns();
    const Stamp stamp = playback_.start_at_ns + static_cast<Stamp>(static_cast<double>(video_time) / playback_.speed);
    const Stamp now = system_clock_ns();
    if (now < stamp) std::this_thread::sleep_for(std::chrono::nanoseconds(stamp - now));
    const double lag = to_seconds(now - stamp);
    stats_.max_lag_s = std::max(stats_.max_lag_s, lag);
    if (lag > 1 / (reader_.fps() * playback_.speed)) ++stats_.late_frames;
    return stamp;
  }

  std::string path_;
  PlaybackOptions playback_;
  VideoReader reader_;
  Stamp first_stamp_ = 0;
  int limit_ = 100, played_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> open_video_file(const fs::path& video, const FrameSourceOptions& o) {
  return std::make_unique<VideoFileSource>(video, o);
}

}  // namespace edgescene::io
