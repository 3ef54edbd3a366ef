#include <cstdio>

#include "eval/datasets/organised_cloud.hpp"
#include "io/frame_source_kinds.hpp"

namespace edgescene::io {
namespace {

namespace fs = std::filesystem;

class OrganisedCloudSource final : public FrameSource {
 public:
  explicit OrganisedCloudSource(const fs::path& p) : label_(p.string()) {
    cloud_ = eval::rgbd_from_organised_cloud(eval::read_pcd(p));
    calibration_.K = cloud_.K;
    std::fprintf(stderr, "%s: K fitted to %zu points (fx %.2f fy %.2f cx %.2f cy %.2f, rms %.3f px)\n", label_.c_str(),
                 cloud_.fit_points, cloud_.K(0, 0), cloud_.K(1, 1), cloud_.K(0, 2), cloud_.K(1, 2), cloud_.fit_rms_px);
  }
  std::optional<SourceFrame> next() override {
    if (done_) return std::nullopt;
    done_ = true;
    ++stats_.frames;
    return SourceFrame{cloud_.rgb, cloud_.depth, 0, label_, std::nullopt};
  }

 private:
  std::string label_;
  eval::OrganisedRgbd cloud_;
  bool done_ = false;
};

}  // namespace

std::unique_ptr<FrameSource> open_organised_cloud(const fs::path& pcd, const FrameSourceOptions&) {
  return std::make_unique<OrganisedCloudSource>(pcd);
}

}  // namespace edgescene::io
