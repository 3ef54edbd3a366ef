#include "eval/datasets/fourda_detections.hpp"

#include <cmath>
#include <fstream>
#include <istream>
#include <stdexcept>

#include "eval/datasets/token_reader.hpp"

namespace edgescene::eval {

namespace {

constexpr std::array<std::pair<int, int>, kBody25Pafs> kPairs = {{
    {1, 8},   {9, 10},  {10, 11}, {8, 9},   {8, 12},  {12, 13}, {13, 14}, {1, 2},   {2, 3},
    {3, 4},   {2, 17},  {1, 5},   {5, 6},   {6, 7},   {5, 18},  {1, 0},   {0, 15},  {0, 16},
    {15, 17}, {16, 18}, {14, 19}, {19, 20}, {14, 21}, {11, 22}, {22, 23}, {11, 24},
}};

// More candidates than this per joint means the stream is misaligned (OpenPose keeps ≤ 128 peaks).
constexpr int kMaxCandidates = 128;
constexpr int kMaxFrames = 10'000'000;

}  // namespace

const std::array<std::pair<int, int>, kBody25Pafs>& body25_paf_pairs() { return kPairs; }

FourDADetections parse_fourda_detections(std::istream& in, const std::string& name, const Eigen::Vector2i& image_size) {
  if (image_size.x() < 1 || image_size.y() < 1)
    throw std::runtime_error("4DA detections " + name + ": image size must be positive");
  TokenReader tok(in, "4DA detections", name);
  FourDADetections out;
  out.skel_type = tok.integer("skeleton type", 0, 100);
  if (out.skel_type != 4)
    tok.fail("skeleton type " + std::to_string(out.skel_type) + " is not supported (only 4 = BODY25)");
  const int frames = tok.integer("frame count", 0, kMaxFrames);
  const double sx = image_size.x() - 1.0, sy = image_size.y() - 1.0;

  // Frames are added as they are read: a header's count alone must not allocate (10 M frames ≈ 12 GB).
  for (int f = 0; f < frames; ++f) {
    tok.set_frame(f);
    Body25Candidates& fr = out.frames.emplace_back();
    for (int j = 0; j < kBody25Joints; ++j) {
      const int n = tok.integer("candidate count", 0, kMaxCandidates);
      auto& c = fr.joints[j];
      c.resize(n);
      for (auto& k : c) k.xy.x() = tok.number("candidate x");
      for (auto& k : c) k.xy.y() = tok.number("candidate y");
      for (auto& k : c) k.score = tok.number("candidate score");
      for (auto& k : c) k.px = {k.xy.x() * sx, k.xy.y() * sy};
    }
    for (int p = 0; p < kBody25Pafs; ++p) {
      const auto [a, b] = kPairs[p];
      Eigen::MatrixXd& m = fr.paf[p];
      m.resize(static_cast<Eigen::Index>(fr.joints[a].size()), static_cast<Eigen::Index>(fr.joints[b].size()));
      for (Eigen::Index r = 0; r < m.rows(); ++r)
        for (Eigen::Index col = 0; col < m.cols(); ++col) m(r, col) = tok.number("PAF score");
    }
  }
  tok.set_frame(-1);
  if (!tok.at_end()) tok.fail("trailing tokens after " + std::to_string(frames) + " frames");
  return out;
}

FourDADetections read_fourda_detections(const std::filesystem::path& file, const Eigen::Vector2i& image_size) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("4DA detections: cannot open " + file.string());
  return parse_fourda_detections(in, file.string(), image_size);
}

}  // namespace edgescene::eval
