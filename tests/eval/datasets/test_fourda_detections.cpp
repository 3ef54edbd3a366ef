#include <gtest/gtest.h>

#include <sstream>

#include "eval/datasets/fourda_detections.hpp"
#include "test_data.hpp"

namespace edgescene::eval {
namespace {

// Writes frames in the 4DA layout (counts, x row, y row, score row per joint; then the PAFs).
std::string to_text(const std::vector<Body25Candidates>& frames) {
  std::ostringstream s;
  s << "4\t" << frames.size() << "\n";
  for (const auto& f : frames) {
    for (const auto& c : f.joints) {
      s << c.size();
      for (const auto& k : c) s << ' ' << k.xy.x();
      for (const auto& k : c) s << ' ' << k.xy.y();
      for (const auto& k : c) s << ' ' << k.score;
      s << ' ';
    }
    for (const auto& m : f.paf)
      for (Eigen::Index r = 0; r < m.rows(); ++r)
        for (Eigen::Index c = 0; c < m.cols(); ++c) s << ' ' << m(r, c);
    s << '\n';
  }
  return s.str();
}

Body25Candidates sample_frame(int seed) {
  Body25Candidates f;
  for (int j = 0; j < kBody25Joints; ++j) {
    const int n = (j + seed) % 3;  // 0, 1 or 2 candidates
    for (int i = 0; i < n; ++i) {
      JointCandidate c;
      c.xy = {0.01 * (j + 1) + 0.5 * i, 0.02 * (j + 1)};
      c.score = 0.1 + 0.03 * j + 0.01 * i;
      f.joints[j].push_back(c);
    }
  }
  for (int p = 0; p < kBody25Pafs; ++p) {
    const auto [a, b] = body25_paf_pairs()[p];
    f.paf[p].resize(f.joints[a].size(), f.joints[b].size());
    for (Eigen::Index r = 0; r < f.paf[p].rows(); ++r)
      for (Eigen::Index c = 0; c < f.paf[p].cols(); ++c) f.paf[p](r, c) = 0.1 * p + r + 0.01 * c;
  }
  return f;
}

FourDADetections parse(const std::string& text, Eigen::Vector2i size = {1032, 776}) {
  std::istringstream in(text);
  return parse_fourda_detections(in, "cam.txt", size);
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

TEST(FourDADetections, PafPairsMatchReadme) {
  const std::array<int, 26> A = {1, 9, 10, 8, 8, 12, 13, 1,  2,  3,  2,  1,  5,
                                 6, 5, 1,  0, 0, 15, 16, 14, 19, 14, 11, 22, 11};
  const std::array<int, 26> B = {8, 10, 11, 9,  12, 13, 14, 2,  3,  4,  17, 5,  6,
                                 7, 18, 0,  15, 16, 17, 18, 19, 20, 21, 22, 23, 24};
  for (int p = 0; p < kBody25Pafs; ++p) EXPECT_EQ(body25_paf_pairs()[p], std::make_pair(A[p], B[p])) << p;
}

TEST(FourDADetections, RoundTripsCandidatesAndRowMajorPafs) {
  const std::vector<Body25Candidates> frames = {sample_frame(0), sample_frame(1)};
  const FourDADetections d = parse(to_text(frames), {101, 51});
  EXPECT_EQ(d.skel_type, 4);
  ASSERT_EQ(d.frames.size(), 2u);
  for (std::size_t f = 0; f < 2; ++f) {
    for (int j = 0; j < kBody25Joints; ++j) {
      ASSERT_EQ(d.frames[f].joints[j].size(), frames[f].joints[j].size());
      for (std::size_t i = 0; i < frames[f].joints[j].size(); ++i) {
        const auto& k = d.frames[f].joints[j][i];
        EXPECT_NEAR((k.xy - frames[f].joints[j][i].xy).norm(), 0, 1e-9);
        EXPECT_NEAR(k.score, frames[f].joints[j][i].score, 1e-9);
        // u = x·(W−1), v = y·(H−1).
        EXPECT_NEAR(k.px.x(), k.xy.x() * 100, 1e-9);
        EXPECT_NEAR(k.px.y(), k.xy.y() * 50, 1e-9);
      }
    }
    for (int p = 0; p < kBody25Pafs; ++p) {
      ASSERT_EQ(d.frames[f].paf[p].rows(), frames[f].paf[p].rows());
      ASSERT_EQ(d.frames[f].paf[p].cols(), frames[f].paf[p].cols());
      EXPECT_NEAR((d.frames[f].paf[p] - frames[f].paf[p]).norm(), 0, 1e-9);
    }
  }
}

TEST(FourDADetections, ErrorsNameFileAndFrame) {
  const std::string ok = to_text({sample_frame(0), sample_frame(2)});
  EXPECT_EQ(error_of(ok), "no error");
  // Drop the last PAF token: frame 1 is truncated.
  const std::string cut = ok.substr(0, ok.find_last_of(' '));
  EXPECT_NE(error_of(cut).find("cam.txt, frame 1: truncated: expected PAF score"), std::string::npos) << error_of(cut);
  EXPECT_NE(error_of(ok + " 0.5").find("trailing tokens"), std::string::npos);
  EXPECT_NE(error_of("4 1 2 0.1 abc").find("frame 0: bad candidate x 'abc'"), std::string::npos);
  EXPECT_NE(error_of("4 1 1.5").find("frame 0: bad candidate count"), std::string::npos);
  EXPECT_NE(error_of("4 1 -1").find("candidate count"), std::string::npos);
  EXPECT_NE(error_of("0 1").find("only 4 = BODY25"), std::string::npos);
  EXPECT_NE(error_of("").find("truncated: expected skeleton type"), std::string::npos);
  EXPECT_NE(error_of("4 1 1 nan 0.5 0.5").find("bad candidate x 'nan'"), std::string::npos);
}

TEST(FourDADetectionsData, ShelfDevMatchesReadme) {
  ES_REQUIRE_DATA(dir, "shelf-dev/detection");
  for (int cam = 0; cam < 5; ++cam) {
    const FourDADetections d = read_fourda_detections(dir / (std::to_string(cam) + ".txt"), {1032, 776});
    ASSERT_EQ(d.frames.size(), 150u);
    long n = 0, slots = 0;
    for (const auto& f : d.frames) {
      for (const auto& c : f.joints) {
        EXPECT_LE(c.size(), 5u);
        n += static_cast<long>(c.size());
        ++slots;
        for (const auto& k : c) {
          EXPECT_GE(k.xy.minCoeff(), 0.0175 - 1e-6);
          EXPECT_LE(k.xy.maxCoeff(), 0.9973 + 1e-6);
          EXPECT_LT(k.px.x(), 1031.0);
          EXPECT_LT(k.px.y(), 775.0);
        }
      }
      for (const auto& m : f.paf) {
        if (m.size() == 0) continue;
        EXPECT_GE(m.minCoeff(), 0.0);
        EXPECT_LE(m.maxCoeff(), 1.18);
      }
    }
    // README: 1.88 candidates per joint per view on average over the five views.
    EXPECT_GT(static_cast<double>(n) / slots, 1.0);
    EXPECT_LT(static_cast<double>(n) / slots, 3.0);
  }
}

}  // namespace
}  // namespace edgescene::eval
