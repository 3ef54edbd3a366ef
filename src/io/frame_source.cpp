#include "io/frame_source.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "eval/datasets/tum_rgbd.hpp"
#include "io/frame_source_kinds.hpp"

namespace edgescene::io {

namespace fs = std::filesystem;

bool is_live_input(const std::string& in) {
  static const char* const kSchemes[] = {"rtsp://", "rtsps://", "http://", "https://", "tcp://", "udp://", "rtmp://"};
  if (in.rfind("/dev/video", 0) == 0) return true;
  return std::any_of(std::begin(kSchemes), std::end(kSchemes), [&](const char* s) { return in.rfind(s, 0) == 0; });
}

bool is_image_file(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), ::tolower);
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".bmp" || e == ".ppm" || e == ".pgm";
}

std::vector<fs::path> sorted_images(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && is_image_file(e.path())) files.push_back(e.path());
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
    const auto na = a.stem().string(), nb = b.stem().string();
    return na.size() != nb.size() ? na.size() < nb.size() : na < nb;  // numeric stems in order
  });
  return files;
}

std::unique_ptr<FrameSource> open_frame_source(const std::vector<std::string>& inputs, const FrameSourceOptions& o) {
  if (inputs.empty()) throw std::runtime_error("no input given");
  const auto is_rgbd = [](const fs::path& p) { return eval::is_tum_rgbd(p) || fs::is_directory(p / "color"); };
  const auto is_images = [&](const std::string& in) {
    const fs::path p(in);
    return !is_live_input(in) && (is_image_file(p) || (fs::is_directory(p) && !is_rgbd(p)));
  };
  if (std::all_of(inputs.begin(), inputs.end(), is_images))
    return open_image_files(std::vector<fs::path>(inputs.begin(), inputs.end()), o);
  if (inputs.size() > 1)
    throw std::runtime_error(
        "one video, RGB-D folder, cloud or stream at a time (several inputs only for image files)");
  const std::string& in = inputs[0];
  if (is_live_input(in)) return open_live_capture(in, o);
  const fs::path p(in);
  if (is_rgbd(p)) return open_rgbd_folder(p, o);
  if (p.extension() == ".pcd" || p.extension() == ".PCD") return open_organised_cloud(p, o);
  return open_video_file(p, o);
}

ImageU8 rgb_from_bgr(const std::uint8_t* bgr, int width, int height, std::size_t row_step) {
  ImageU8 img(width, height, 3);
  const cv::Mat src(height, width, CV_8UC3, const_cast<std::uint8_t*>(bgr), row_step);
  cv::Mat view(height, width, CV_8UC3, img.data.data());
  cv::cvtColor(src, view, cv::COLOR_BGR2RGB);
  return img;
}

}  // namespace edgescene::io
