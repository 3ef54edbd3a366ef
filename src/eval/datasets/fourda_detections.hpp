#pragma once
// Reader for the 4D Association (Zhang et al., CVPR 2020) detection text format: per camera one file
// `detection/<cam>.txt` with OpenPose BODY_25 per-joint candidates and PAF scores between them, as
// shipped with the 4DA Shelf package (docs/evaluation.md describes the layout).
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

namespace edgescene::eval {

constexpr int kBody25Joints = 25;
constexpr int kBody25Pafs = 26;

/// The 26 BODY_25 PAF limbs (joint A, joint B) in the file's order (= OpenPose's PAF channel order).
/// PAF matrix p has rows = candidates of A, columns = candidates of B.
const std::array<std::pair<int, int>, kBody25Pafs>& body25_paf_pairs();

/// One joint candidate of one view.
struct JointCandidate {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  ///< as stored: normalised to [0, 1]
  Eigen::Vector2d px = Eigen::Vector2d::Zero();  ///< pixels: u = x·(W−1), v = y·(H−1)
  double score = 0;                              ///< OpenPose heatmap peak value
};

/// All candidates of one view in one frame (bottom-up: not yet grouped into persons).
struct Body25Candidates {
  std::array<std::vector<JointCandidate>, kBody25Joints> joints;
  /// paf[p](i, j): PAF score between candidate i of joint A[p] and candidate j of joint B[p], as
  /// stored (before the 0.2 power 4DA applies when it loads them).
  std::array<Eigen::MatrixXd, kBody25Pafs> paf;
};

struct FourDADetections {
  int skel_type = 4;  ///< 4DA's skeleton enum; only 4 (BODY25) is supported
  std::vector<Body25Candidates> frames;
};

/// Parses one detection stream (the whole file as one whitespace-separated token stream). `name`
/// appears in error messages; `image_size` (W, H) converts normalised coordinates to pixels.
/// Throws std::runtime_error naming the file and frame on truncation, garbage, negative counts,
/// unsupported skeleton types or trailing tokens.
FourDADetections parse_fourda_detections(std::istream& in, const std::string& name, const Eigen::Vector2i& image_size);

/// Reads `file` (see parse_fourda_detections).
FourDADetections read_fourda_detections(const std::filesystem::path& file, const Eigen::Vector2i& image_size);

}  // namespace edgescene::eval
