#pragma once
// The concrete frame sources behind open_frame_source (one .cpp each).
#include <filesystem>
#include <vector>

#include "io/frame_source.hpp"

namespace edgescene::io {

/// Image files and folders of images (sorted by numeric stem), in the order given. Unrelated stills:
/// stamped 10 s apart so that the detector runs on each.
std::unique_ptr<FrameSource> open_image_files(const std::vector<std::filesystem::path>& inputs,
                                              const FrameSourceOptions& options);
/// A video file read frame by frame (never all in memory: 1088 × 1920 × 100 frames is 600 MB).
std::unique_ptr<FrameSource> open_video_file(const std::filesystem::path& video, const FrameSourceOptions& options);
/// An RGB-D folder (TUM or slambook layout): intrinsics, depth, and with poses per-frame poses in a
/// floor-calibrated world (z up, floor z = 0). Frames are read when handed out.
std::unique_ptr<FrameSource> open_rgbd_folder(const std::filesystem::path& dir, const FrameSourceOptions& options);
/// An organised RGB-D cloud (.pcd: colour + z per pixel): one frame, K fitted to its points.
std::unique_ptr<FrameSource> open_organised_cloud(const std::filesystem::path& pcd, const FrameSourceOptions& options);
/// A live camera device or stream URL with reconnection (LiveCaptureOptions).
std::unique_ptr<FrameSource> open_live_capture(const std::string& input, const FrameSourceOptions& options);

bool is_image_file(const std::filesystem::path& p);
/// The image files of a folder, numeric stems in numeric order (shorter stems first, then by name).
std::vector<std::filesystem::path> sorted_images(const std::filesystem::path& dir);

}  // namespace edgescene::io
