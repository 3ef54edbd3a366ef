#include "io/video_reader.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace edgescene::io {

struct VideoReader::Impl {
  std::filesystem::path path;
  cv::VideoCapture cap;
  cv::Mat bgr;
  int width = 0, height = 0;
  double fps = 30;
  long count = 0, read = 0;
  Stamp last_stamp = -1;
};

namespace {

// A property as the container reports it, 0 when it is not finite or outside [0, max]: a broken file can
// report anything, and casting such a double to an integer is undefined.
double reported(double value, double max) { return value >= 0 && value <= max ? value : 0; }

}  // namespace

VideoReader::VideoReader(const std::filesystem::path& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw std::runtime_error(path.string() + ": cannot open video (missing or not a file)");
  if (!impl_->cap.open(path.string(), cv::CAP_FFMPEG) || !impl_->cap.isOpened())
    throw std::runtime_error(path.string() + ": cannot open video (no decoder reads it: corrupt or truncated?)");
  impl_->width = static_cast<int>(reported(impl_->cap.get(cv::CAP_PROP_FRAME_WIDTH), 1e5));
  impl_->height = static_cast<int>(reported(impl_->cap.get(cv::CAP_PROP_FRAME_HEIGHT), 1e5));
  // index / fps must stay a time an int64 of nanoseconds holds: a rate below 0.001 Hz is not used.
  const double fps = reported(impl_->cap.get(cv::CAP_PROP_FPS), 1e6);
  if (fps >= 1e-3) impl_->fps = fps;
  impl_->count = static_cast<long>(reported(impl_->cap.get(cv::CAP_PROP_FRAME_COUNT), 1e12));
  if (impl_->width <= 0 || impl_->height <= 0)
    throw std::runtime_error(path.string() + ": cannot open video (no frame size)");
}

VideoReader::~VideoReader() = default;
VideoReader::VideoReader(VideoReader&&) noexcept = default;
VideoReader& VideoReader::operator=(VideoReader&&) noexcept = default;

namespace {

// The decoder's presentation time of the frame just read; the nominal index / fps when the container
// gives none or it does not advance (some streams report 0 throughout). Strictly increasing.
Stamp next_stamp(cv::VideoCapture& cap, long index, double fps, Stamp& last_stamp) {
  const double msec = cap.get(cv::CAP_PROP_POS_MSEC);
  Stamp stamp = from_seconds(static_cast<double>(index) / fps);
  // Beyond 10¹² ms (31 years) the time is garbage, and past ±9.2·10¹² ms its cast undefined.
  if (std::isfinite(msec) && msec >= 0 && msec < 1e12 && (index == 0 || from_seconds(msec * 1e-3) > last_stamp))
    stamp = from_seconds(msec * 1e-3);
  return last_stamp = std::max(stamp, last_stamp + 1);
}

}  // namespace

bool VideoReader::read(VideoFrame& frame) {
  Impl& s = *impl_;
  if (!s.cap.read(s.bgr) || s.bgr.empty() || s.bgr.type() != CV_8UC3) return false;
  frame.index = s.read++;
  frame.stamp = next_stamp(s.cap, frame.index, s.fps, s.last_stamp);
  frame.rgb = ImageU8(s.bgr.cols, s.bgr.rows, 3);
  cv::Mat view(s.bgr.rows, s.bgr.cols, CV_8UC3, frame.rgb.data.data());
  cv::cvtColor(s.bgr, view, cv::COLOR_BGR2RGB);
  return true;
}

bool VideoReader::skip() {
  Impl& s = *impl_;
  if (!s.cap.grab()) return false;
  next_stamp(s.cap, s.read++, s.fps, s.last_stamp);
  return true;
}

int VideoReader::width() const { return impl_->width; }
int VideoReader::height() const { return impl_->height; }
double VideoReader::fps() const { return impl_->fps; }
long VideoReader::frame_count() const { return impl_->count; }
long VideoReader::frames_read() const { return impl_->read; }
const std::filesystem::path& VideoReader::path() const { return impl_->path; }

bool is_video_file(const std::filesystem::path& path) {
  std::string e = path.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const char* v : {".mp4", ".avi", ".mov", ".mkv", ".webm", ".m4v", ".mpg", ".mpeg"})
    if (e == v) return true;
  return false;
}

}  // namespace edgescene::io
