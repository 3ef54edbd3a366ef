#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "eval/datasets/rgbd_floor_calibration.hpp"
#include "eval/datasets/rgbd_sequence.hpp"
#include "eval/datasets/tum_rgbd.hpp"
#include "io/frame_source_kinds.hpp"

namespace edgescene::io {
namespace {

namespace fs = std::filesystem;

struct RgbdEntry {
  Stamp stamp = 0;
  fs::path rgb, depth;  // depth empty: none
  std::optional<Eigen::Isometry3d> T_world_camera;
};

/// A posed sequence's K and floor alignment. With poses the signed fy stays (ICL-NUIM's fy < 0 is part
/// of its pose convention); without, |fy| keeps the camera frame right-handed with y down, as the
/// RANSAC floor expects.
Eigen::Isometry3d sequence_calibration(const eval::RgbdSequence& seq, SourceCalibration* cal) {
  const bool posed = !seq.T_world_camera.empty();
  const auto& I = seq.intrinsics;
  cal->K << I.fx, 0, I.cx, 0, posed ? I.fy : std::abs(I.fy), I.cy, 0, 0, 1;
  if (!posed) return Eigen::Isometry3d::Identity();
  const eval::FloorCalibration fc = eval::calibrate_floor(seq);
  cal->extrinsics = fc.refined ? "sequence poses, floor calibrated (" + std::to_string(fc.inliers) + " floor points)"
                               : "sequence poses, floor from the height percentile (plane fit failed)";
  return fc.align;
}

class RgbdFolderSource final : public FrameSource {
 public:
  RgbdFolderSource(const fs::path& p, const FrameSourceOptions& o) {
    const std::size_t limit = o.max_frames > 0 ? std::size_t(o.max_frames) : SIZE_MAX;
    if (eval::is_tum_rgbd(p)) {  // TUM RGB-D benchmark layout: rgb.txt, depth.txt, groundtruth.txt
      const eval::TumSequence tum = eval::open_tum_rgbd(p);
      if (tum.frames.empty()) throw std::runtime_error(p.string() + ": no colour image has a depth image within 20 ms");
      if (tum.unmatched_rgb)
        std::fprintf(stderr, "%s: %zu colour images without depth skipped\n", p.c_str(), tum.unmatched_rgb);
      const eval::RgbdSequence seq = eval::as_rgbd_sequence(tum);
      const Eigen::Isometry3d align = sequence_calibration(seq, &calibration_);
      depth_scale_ = tum.intrinsics.depth_scale;
      for (std::size_t i = 0; i < tum.frames.size() && entries_.size() < limit; ++i) {
        const eval::TumFrame& t = tum.frames[i];
        RgbdEntry e{Stamp(std::llround(t.stamp * 1e9)), t.rgb, t.depth, std::nullopt};
        if (!seq.T_world_camera.empty()) e.T_world_camera = align * seq.T_world_camera[i];
        entries_.push_back(std::move(e));
      }
    } else {  // slambook layout: color/, depth/, pose.txt; 30 Hz
      const auto seq = eval::open_rgbd_sequence(p, eval::RgbdPoses::kOptional);
      const Eigen::Isometry3d align = sequence_calibration(seq, &calibration_);
      depth_scale_ = seq.intrinsics.depth_scale;
      const auto colours = sorted_images(p / "color");
      for (std::size_t i = 0; i < colours.size() && entries_.size() < limit; ++i) {
        RgbdEntry e{Stamp(i) * 1'000'000'000 / 30, colours[i], {}, std::nullopt};
        if (i < seq.T_world_camera.size()) e.T_world_camera = align * seq.T_world_camera[i];
        if (i < seq.depth_files.size()) e.depth = seq.depth_files[i];
        entries_.push_back(std::move(e));
      }
    }
    if (entries_.empty()) throw std::runtime_error(p.string() + ": no colour images");
  }

  std::optional<SourceFrame> next() override {
    if (next_ >= entries_.size()) return std::nullopt;
    const RgbdEntry& e = entries_[next_++];
    const cv::Mat bgr = cv::imread(e.rgb.string(), cv::IMREAD_COLOR);
    if (bgr.empty()) throw std::runtime_error("cannot read image: " + e.rgb.string());
    SourceFrame f{rgb_from_bgr(bgr.data, bgr.cols, bgr.rows, bgr.step), {}, e.stamp, e.rgb.string(), e.T_world_camera};
    if (!e.depth.empty()) {
      const auto raw = eval::read_depth_image(e.depth);
      f.depth = DepthImage(raw.width, raw.height, 1);
      for (std::size_t k = 0; k < raw.raw.size(); ++k) f.depth.data[k] = float(raw.raw[k] * depth_scale_);
    }
    ++stats_.frames;
    return f;
  }

 private:
  std::vector<RgbdEntry> entries_;
  double depth_scale_ = 0;
  std::size_t next_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> open_rgbd_folder(const fs::path& dir, const FrameSourceOptions& o) {
  return std::make_unique<RgbdFolderSource>(dir, o);
}

}  // namespace edgescene::io
