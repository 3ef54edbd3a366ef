#pragma once
// The per-voxel Bayes update of the integration's hot loop, on VoxelMap's 16-bit log-probability codes
// for the default 16 classes: code ← encode(clamp(l − LSE(l), floor, 0)), l = decode(code) + log(a),
// where a is the product of the voxel's point likelihoods in this frame (any positive scale).
//
// The project builds for baseline x86-64 (SSE2: binaries that run anywhere). There, the code conversions
// and every select of this loop cost several instructions each; an AVX2 build of the very same code ran
// ≈ 2.2× faster when measured (docs/decisions.md), so it is compiled twice and picked at run time. The AVX2 copy does
// not use FMA (no contraction: the same IEEE single operations in the same order), so both give identical codes; test
// ClassFusion.Avx2AndBaselineGiveIdenticalCodesAndMatchTheLogFusion.
#include <cstddef>
#include <cstdint>

namespace edgescene::map {

inline constexpr int kFusedClasses = 16;  ///< the class count with a fixed-size kernel (semantic::kNumClasses)
/// A per-voxel product of likelihoods is rescaled so that it stays above this (the smallest normal float
/// is 1.2e-38): the integration rescales every few points, the fusion clamps to it before the log.
inline constexpr float kTiny = 1e-37f;

/// The update for n voxels at once, kFusedClasses classes each: voxel i has its codes at
/// codes + slots[i]·kFusedClasses and its product at a + i·kFusedClasses; `code_scale` = log-probability
/// per code unit (negative), `log_floor` = the map's floor. Consecutive voxels are independent: they are
/// fused 8 at a time, interleaved, so that their dependency chains (log → max → exp → sum → log) overlap.
/// Runs the AVX2 copy when the CPU has it.
void fuse_likelihood_products(std::uint16_t* codes, const std::uint32_t* slots, const float* a, std::size_t n,
                              float code_scale, float log_floor);
/// The update of one voxel's codes, baseline instructions only (the reference the tests compare with).
void fuse_likelihood_product_baseline(std::uint16_t* code, const float* a, float code_scale, float log_floor);
/// Whether fuse_likelihood_products runs the AVX2 copy on this CPU.
bool class_fusion_uses_avx2();

}  // namespace edgescene::map
