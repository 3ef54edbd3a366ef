#pragma once
// Which video is which calibrated camera (edgescene mocap): by name — the video's file stem and the
// camera id agree once case, separators and leading zeros are ignored (cam01.mp4 ↔ cam01, cam_01,
// Cam-1) — else, when no video is named after any camera and the counts agree, by order (natural sort
// of the file names against the calibration's camera order), with a warning.
#include <filesystem>
#include <string>
#include <vector>

#include "core/rig.hpp"

namespace edgescene::runtime {

struct VideoMatch {
  Rig rig;                                    ///< the matched cameras, in calibration order
  std::vector<std::filesystem::path> videos;  ///< videos[i] is rig.cameras[i]'s
  std::vector<std::string> warnings;          ///< order fallback, cameras without a video
};

/// "cam_01" → "cam1": lower case, letters and digits only, leading zeros of each number dropped.
std::string camera_name_key(const std::string& name);

/// The video files of the arguments: a folder gives its video files (io::is_video_file), in natural
/// order; a file is taken as it is. Throws std::runtime_error for a missing path or an empty folder.
std::vector<std::filesystem::path> list_videos(const std::vector<std::string>& args);

/// Matches videos to cameras. Errors (std::runtime_error, one line): a video named after no camera of
/// the calibration while others match; two videos for one camera; fewer than two cameras with video;
/// unnamed videos whose count differs from the cameras'. Cameras left without a video are dropped with
/// a warning (the rest still triangulate).
VideoMatch match_videos(const Rig& rig, const std::vector<std::filesystem::path>& videos);

}  // namespace edgescene::runtime
