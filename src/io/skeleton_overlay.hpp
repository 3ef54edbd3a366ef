#pragma once
// A view with the fused 3D skeletons reprojected onto it (colour per track id, "P<id>" at the head)
// over the sensor's own 2D detections (thin grey), written as PNG: how a person checks a result.
#include <filesystem>
#include <vector>

#include "core/camera.hpp"
#include "core/image.hpp"
#include "core/person.hpp"

namespace edgescene::io {

/// Throws std::runtime_error "<path>: …" when the PNG cannot be written.
void write_skeleton_overlay(const std::filesystem::path& path, const ImageU8& rgb, const Camera& camera,
                            const std::vector<Person3D>& fused, const PoseView& detections);

}  // namespace edgescene::io
