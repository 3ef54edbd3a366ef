#pragma once
// Stage 4: per-point class distributions from the segmentation: each point is projected into the
// colour image, the C logits are interpolated bilinearly on their grid and turned into probabilities
// by a tempered softmax (docs/reference/original-system.md §3.9 step 5), then merged into the 16-class taxonomy.
#include <Eigen/Core>
#include <span>
#include <vector>

#include "sensor/class_logits.hpp"

namespace edgescene::sensor::cloud {

struct LogitProjectionOptions {
  double temperature = 0.25;  ///< p ∝ exp(T·(l − max l)) (docs/reference/original-system.md §3.9 step 5)
  /// Threads: 1 = single-threaded, ≤ 0 = the hardware's count; any value gives identical results.
  int threads = 1;
};

/// Colour-image pixel of every camera-frame point (NaN for points with z ≤ 0).
std::vector<Eigen::Vector2f> project_to_image(std::span<const Eigen::Vector3f> points, const Eigen::Matrix3d& K);

/// Output class of each of the logits' classes: identity for 16, the authors' 32-class ADE20K-indoor
/// remap for 32 (core from_segmentation32). Throws std::invalid_argument for other class counts.
std::vector<int> logit_class_map(int num_logit_classes, int num_classes);

/// Writes pixels.size() rows of num_classes probabilities into probs (resized) and the argmax class
/// of each row into argmax. Pixels outside the logits' image (or NaN) get the uniform distribution and
/// argmax −1. Empty logits: every row uniform.
void project_logits(std::span<const Eigen::Vector2f> pixels, const ClassLogits& logits, int num_classes,
                    std::vector<float>& probs, std::vector<int>& argmax, const LogitProjectionOptions& options = {});

}  // namespace edgescene::sensor::cloud
