#pragma once
// A view's 2D poses drawn onto its image and written as PNG: white boxes, COCO-17 limbs coloured by
// joint, occluded joints orange (the feedback's occlusion flags).
#include <filesystem>

#include "core/image.hpp"
#include "core/person.hpp"

namespace edgescene::io {

void write_pose_overlay(const ImageU8& rgb, const PoseView& view, const std::filesystem::path& png);

}  // namespace edgescene::io
