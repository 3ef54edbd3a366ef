#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <stdexcept>

#include "io/frame_source_kinds.hpp"

namespace edgescene::io {
namespace {

namespace fs = std::filesystem;

class ImageFilesSource final : public FrameSource {
 public:
  ImageFilesSource(std::vector<fs::path> files, int max_frames) : files_(std::move(files)) {
    if (max_frames > 0 && files_.size() > std::size_t(max_frames)) files_.resize(std::size_t(max_frames));
  }
  std::optional<SourceFrame> next() override {
    if (next_ >= files_.size()) return std::nullopt;
    const fs::path& f = files_[next_];
    const cv::Mat bgr = cv::imread(f.string(), cv::IMREAD_COLOR);
    if (bgr.empty()) throw std::runtime_error("cannot read image: " + f.string());
    constexpr Stamp kApart = 10'000'000'000;  // 10 s: the detector runs on every still
    SourceFrame out{
        rgb_from_bgr(bgr.data, bgr.cols, bgr.rows, bgr.step), {}, Stamp(next_) * kApart, f.string(), std::nullopt};
    ++next_, ++stats_.frames;
    return out;
  }

 private:
  std::vector<fs::path> files_;
  std::size_t next_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> open_image_files(const std::vector<fs::path>& inputs, const FrameSourceOptions& o) {
  std::vector<fs::path> files;
  for (const fs::path& p : inputs) {
    if (fs::is_directory(p)) {
      const auto in_dir = sorted_images(p);
      files.insert(files.end(), in_dir.begin(), in_dir.end());
    } else if (fs::exists(p)) {
      files.push_back(p);
    } else {
      throw std::runtime_error("cannot open input (no such file): " + p.string());
    }
  }
  if (files.empty()) throw std::runtime_error("no images in the input");
  return std::make_unique<ImageFilesSource>(std::move(files), o.max_frames);
}

}  // namespace edgescene::io
