#pragma once
// Where a sensor's frames come from: image files, a video file, an RGB-D folder, an organised RGB-D
// cloud, or a live camera / stream (a V4L2 device or an rtsp/http/tcp/udp URL). One FrameSource per
// input kind; `open_frame_source` picks it from the input's name. OpenCV stays in the .cpp files.
#include <Eigen/Geometry>
#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/image.hpp"
#include "core/stamp.hpp"

namespace edgescene::io {

/// One frame: colour (RGB), depth (m; empty: none), its stamp, a label for messages and outputs, and
/// the camera pose when the input has one per frame (a posed RGB-D sequence).
struct SourceFrame {
  ImageU8 rgb;
  DepthImage depth;
  Stamp stamp = 0;
  std::string label;
  std::optional<Eigen::Isometry3d> T_world_camera;
};

/// What a source knows about its camera before any rig file: K (all zero: unknown) and where the
/// per-frame poses come from ("none" when it has none).
struct SourceCalibration {
  Eigen::Matrix3d K = Eigen::Matrix3d::Zero();
  std::string extrinsics = "none";
};

/// Counters of a source. Live streams: reopenings after a drop and the time without frames they
/// cost (last frame before the drop → first frame after). Paced recordings: frames handed out after
/// their scheduled time had passed by more than one frame period (the consumer could not keep up).
struct SourceStats {
  long frames = 0;
  long reconnects = 0;
  double gap_total_s = 0, gap_max_s = 0;
  long late_frames = 0;
  double max_lag_s = 0;  ///< paced: the largest delay of a frame behind its schedule
  /// Live: frames captured but replaced by a newer one before they were taken (the consumer is slower
  /// than the camera; it always gets the newest frame, never a stale queue).
  long dropped_frames = 0;
};

/// Playback of a recording in real time (distributed runs: every sensor plays its own camera's video
/// and the backend pairs the same instant by stamp). Frame i (counted from the first one played, after
/// --skip) at video time t_i = i / fps is handed out at wall time start_at + t_i / speed and stamped with
/// exactly that time, so sensors given the same start_at and speed stamp the same instant alike
/// whichever machine they run on, and stamps stay on the wall clock at any speed.
struct PlaybackOptions {
  bool paced = false;     ///< false: as fast as read, stamped with video time (t_i, from 0)
  Stamp start_at_ns = 0;  ///< system-clock epoch ns of frame 0; 0: the moment the first frame is read
  double speed = 1;       ///< playback speed factor (0.25: four times slower than recorded)
};

/// Live camera / stream input (cv::VideoCapture: V4L2 for /dev/videoN, FFMPEG for URLs). A capture
/// thread reads at the camera's rate and keeps the newest frame, stamped with the system clock (epoch
/// ns, NTP-synchronised across machines) right after capture; next() hands out the newest one.
/// A read that fails closes the stream and reopens it after a backoff that starts at backoff_initial_s
/// and doubles up to backoff_max_s; each successful reopening counts one reconnect and its gap.
struct LiveCaptureOptions {
  double backoff_initial_s = 0.25;  ///< first wait after a drop (a restarting camera / server needs a moment)
  double backoff_max_s = 5;         ///< the wait stops doubling here (bounds the latency of noticing a return)
  /// Give up (next() returns nothing, error() says why) once a drop has lasted this long; 0: never (a
  /// live sensor waits for its camera; it says so on stderr at every attempt, so it never hangs silently).
  double max_reconnect_s = 0;
  double first_open_timeout_s = 10;  ///< a stream that never delivered a frame is an error after this (a typo'd URL)
  int open_timeout_ms = 5000;        ///< one open attempt (CAP_PROP_OPEN_TIMEOUT_MSEC)
  int read_timeout_ms = 5000;        ///< one frame read; longer silence counts as a drop (CAP_PROP_READ_TIMEOUT_MSEC)
  bool log = true;                   ///< one stderr line per drop / attempt / reconnect
  const std::atomic<bool>* stop = nullptr;  ///< set: stop waiting for the stream (SIGINT / SIGTERM)
};

struct FrameSourceOptions {
  int max_frames = 0;  ///< 0: all (a video file: its first 100; a live stream: until stopped)
  int skip = 0;        ///< video frames dropped before the first one handed out
  PlaybackOptions playback;
  LiveCaptureOptions live;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// The next frame, or nullopt at the end (of the input, of max_frames, or a live stream given up:
  /// error() is then non-empty). Throws std::runtime_error for an unreadable file.
  virtual std::optional<SourceFrame> next() = 0;
  virtual const SourceCalibration& calibration() const { return calibration_; }
  virtual SourceStats stats() const { return stats_; }
  /// Why a live source stopped early; empty when it ended normally.
  const std::string& error() const { return error_; }
  virtual bool live() const { return false; }
  /// True when stamps are system-clock epoch ns (live capture, paced playback): a backend can pair them.
  virtual bool wall_clock_stamps() const { return live(); }

 protected:
  SourceCalibration calibration_;
  SourceStats stats_;
  std::string error_;
};

/// True for /dev/video* and rtsp://, rtsps://, http://, https://, tcp://, udp://, rtmp:// URLs.
bool is_live_input(const std::string& input);

/// The source of these inputs: several image files / image folders (one source), or exactly one video,
/// RGB-D folder (slambook layout: color/, depth/, pose.txt; or TUM: rgb.txt, depth.txt), organised
/// cloud (.pcd) or live input. Throws std::runtime_error with the input's name when it cannot be opened.
std::unique_ptr<FrameSource> open_frame_source(const std::vector<std::string>& inputs,
                                               const FrameSourceOptions& options = {});

/// Interleaved 8-bit BGR (OpenCV's order) → RGB image.
ImageU8 rgb_from_bgr(const std::uint8_t* bgr, int width, int height, std::size_t row_step);

}  // namespace edgescene::io
