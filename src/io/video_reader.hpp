#pragma once
// Frames of one recorded video (any container OpenCV's FFMPEG backend reads), one at a time, as RGB
// images stamped with the video's own frame times. OpenCV stays in the .cpp.
#include <filesystem>
#include <memory>
#include <string>

#include "core/image.hpp"
#include "core/stamp.hpp"

namespace edgescene::io {

struct VideoFrame {
  ImageU8 rgb;      ///< 3 channels, RGB order
  Stamp stamp = 0;  ///< the frame's presentation time from the start of the video (ns)
  long index = 0;   ///< 0-based frame number
};

class VideoReader {
 public:
  /// Throws std::runtime_error "<path>: cannot open video (…)" when the file is missing or no decoder
  /// reads it (a truncated MP4 loses its index and fails here).
  explicit VideoReader(const std::filesystem::path& path);
  ~VideoReader();
  VideoReader(VideoReader&&) noexcept;
  VideoReader& operator=(VideoReader&&) noexcept;

  /// The next frame; false at the end of the video or when a frame cannot be decoded.
  bool read(VideoFrame& frame);
  /// Steps over the next frame without converting it; false at the end of the video.
  bool skip();

  int width() const;
  int height() const;
  double fps() const;        ///< the container's frame rate; 30 when it gives none
  long frame_count() const;  ///< the container's count (may be an estimate; 0 when unknown)
  long frames_read() const;
  const std::filesystem::path& path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// True for the file extensions read as videos (.mp4 .avi .mov .mkv .webm .m4v .mpg .mpeg, any case).
bool is_video_file(const std::filesystem::path& path);

}  // namespace edgescene::io
