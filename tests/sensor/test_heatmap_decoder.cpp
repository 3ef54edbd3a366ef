#include "sensor/heatmap_decoder.hpp"

#include <Eigen/LU>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace edgescene::sensor {
namespace {

/// Adds peak · exp(−½ dᵀ Σ⁻¹ d) centred at `mu` (cells) to one plane.
void add_gaussian(JointHeatmaps& hm, int k, Eigen::Vector2d mu, Eigen::Matrix2d cov, double peak) {
  const Eigen::Matrix2d info = cov.inverse();
  float* p = hm.joint(k);
  for (int y = 0; y < hm.height; ++y)
    for (int x = 0; x < hm.width; ++x) {
      const Eigen::Vector2d d(x - mu.x(), y - mu.y());
      p[y * hm.width + x] += float(peak * std::exp(-0.5 * d.dot(info * d)));
    }
}

JointHeatmaps empty_maps(int w = 48, int h = 48) {
  JointHeatmaps hm;
  hm.width = w;
  hm.height = h;
  hm.heat.assign(std::size_t(kCocoJoints) * w * h, 0.0f);
  hm.grid_to_image << 1, 0, 0, 0, 1, 0;
  return hm;
}

TEST(HeatmapDecoder, SubPixelGaussianPeakAndCovariance) {
  JointHeatmaps hm = empty_maps();
  Eigen::Matrix2d cov;
  cov << 2.0, 0.6, 0.6, 1.5;
  for (int k = 0; k < kCocoJoints; ++k) add_gaussian(hm, k, {10.3 + k, 20.7 - 0.4 * k}, cov, 0.9);
  HeatmapDecoderOptions exact;  // no truncation: the moments are the Gaussian's own
  exact.cov_threshold = 0;
  exact.cov_window = 12;
  const Person2D p = decode_heatmaps(hm, exact);
  const Person2D q = decode_heatmaps(hm);  // defaults: window and threshold truncate the tails
  for (int k = 0; k < kCocoJoints; ++k) {
    const Eigen::Vector2d mu(10.3 + k, 20.7 - 0.4 * k);
    EXPECT_LT((p.keypoints[k].px - mu).norm(), 0.1) << k;
    EXPECT_LT((q.keypoints[k].px - mu).norm(), 0.1) << k;
    EXPECT_NEAR(p.keypoints[k].conf, 0.9, 0.1);
    EXPECT_LT((p.keypoints[k].cov - cov).cwiseAbs().maxCoeff(), 0.05 * cov.maxCoeff()) << p.keypoints[k].cov;
    // Truncated at heat 0.05 (≈ 2.4 σ): smaller but the same shape, within 25 %.
    EXPECT_LT((q.keypoints[k].cov - cov).cwiseAbs().maxCoeff(), 0.25 * cov.maxCoeff()) << q.keypoints[k].cov;
    EXPECT_LE(q.keypoints[k].cov.determinant(), p.keypoints[k].cov.determinant());
  }
  EXPECT_NEAR(p.score, 0.9, 0.1);
  EXPECT_EQ(p.keypoints[kNeck].conf, 0);
  EXPECT_EQ(p.keypoints[kMidHip].conf, 0);
}

TEST(HeatmapDecoder, GridToImageMapsPositionAndCovariance) {
  JointHeatmaps hm = empty_maps();
  hm.grid_to_image << 4, 0, 100, 0, 4, 50;  // stride 4, crop at (100, 50)
  hm.track_id = 7;
  const Eigen::Matrix2d cov = Eigen::Matrix2d::Identity() * 1.2;
  for (int k = 0; k < kCocoJoints; ++k) add_gaussian(hm, k, {24.25, 12.5}, cov, 0.8);
  HeatmapDecoderOptions exact;
  exact.cov_threshold = 0;
  exact.cov_window = 12;
  const Person2D p = decode_heatmaps(hm, exact);
  EXPECT_NEAR(p.keypoints[kNose].px.x(), 100 + 4 * 24.25, 0.4);
  EXPECT_NEAR(p.keypoints[kNose].px.y(), 50 + 4 * 12.5, 0.4);
  EXPECT_NEAR(p.keypoints[kNose].cov(0, 0), 16 * 1.2, 16 * 1.2 * 0.05);
  EXPECT_NEAR(p.keypoints[kNose].cov(0, 1), 0, 0.2);
  EXPECT_EQ(p.track_id, 7);
  EXPECT_NEAR(p.box[0], p.keypoints[kNose].px.x(), 1e-9);
}

TEST(HeatmapDecoder, OffsetsOverrideTheHeatmapRefinement) {
  JointHeatmaps hm = empty_maps();
  for (int k = 0; k < kCocoJoints; ++k) add_gaussian(hm, k, {30, 8}, Eigen::Matrix2d::Identity(), 0.7);
  hm.offsets.assign(2 * hm.heat.size(), 0.0f);
  const std::size_t plane = std::size_t(hm.width) * hm.height;
  for (int k = 0; k < kCocoJoints; ++k) {
    hm.offsets[(2 * k) * plane + 8 * hm.width + 30] = 0.4f;       // dy
    hm.offsets[(2 * k + 1) * plane + 8 * hm.width + 30] = -0.3f;  // dx
  }
  const Person2D p = decode_heatmaps(hm);
  EXPECT_NEAR(p.keypoints[kLWrist].px.x(), 29.7, 1e-5);
  EXPECT_NEAR(p.keypoints[kLWrist].px.y(), 8.4, 1e-5);
}

TEST(HeatmapDecoder, CoarseLocationPicksTheNearerOfTwoBlobs) {
  JointHeatmaps hm = empty_maps();
  add_gaussian(hm, kLAnkle, {10, 10}, Eigen::Matrix2d::Identity(), 0.8);
  add_gaussian(hm, kLAnkle, {38, 40}, Eigen::Matrix2d::Identity(), 0.75);  // slightly weaker
  EXPECT_NEAR(decode_heatmaps(hm).keypoints[kLAnkle].px.x(), 10, 0.1);
  hm.coarse[kLAnkle] = Eigen::Vector2f(36, 41);
  const Person2D p = decode_heatmaps(hm);
  EXPECT_NEAR(p.keypoints[kLAnkle].px.x(), 38, 0.1);
  EXPECT_NEAR(p.keypoints[kLAnkle].px.y(), 40, 0.1);
}

TEST(HeatmapDecoder, WeakJointsAreMissingAndSigmaIsFloored) {
  JointHeatmaps hm = empty_maps();
  add_gaussian(hm, kNose, {5, 5}, Eigen::Matrix2d::Identity(), 0.2);         // below 0.30
  add_gaussian(hm, kLEye, {5, 5}, Eigen::Matrix2d::Identity() * 1e-4, 0.9);  // a single hot cell
  const Person2D p = decode_heatmaps(hm);
  EXPECT_EQ(p.keypoints[kNose].conf, 0);
  EXPECT_FALSE(p.keypoints[kNose].valid());
  EXPECT_GT(p.keypoints[kLEye].conf, 0.8);
  const double floor2 = HeatmapDecoderOptions{}.min_sigma_cells * HeatmapDecoderOptions{}.min_sigma_cells;
  EXPECT_NEAR(p.keypoints[kLEye].cov(0, 0), floor2, 1e-9);
  EXPECT_NEAR(p.keypoints[kLEye].cov(1, 1), floor2, 1e-9);
  EXPECT_EQ(p.num_valid(), 1);
}

TEST(HeatmapDecoder, InconsistentHeatmapsThrow) {
  JointHeatmaps hm = empty_maps();
  hm.heat.pop_back();
  EXPECT_THROW(decode_heatmaps(hm), std::invalid_argument);
  JointHeatmaps bad_offsets = empty_maps();
  bad_offsets.offsets.assign(5, 0.0f);
  EXPECT_THROW(decode_heatmaps(bad_offsets), std::invalid_argument);
}

}  // namespace
}  // namespace edgescene::sensor
