#pragma once
// Helpers shared by backend / replay / demo: the rig argument (a file, or "sim[:C]" for the simulated
// world's rig) and one JSON line per fused frame set, written with doubles at full precision so that a
// replay can be compared with the live run byte for byte.
#include <string>

#include <nlohmann/json.hpp>

#include "backend/pose3d/pose_pipeline.hpp"
#include "core/rig.hpp"

namespace edgescene::runtime {

/// "sim" or "sim:C" → the demo world's ring rig of C cameras (default 20); else a rig file (core/rig_io).
Rig load_rig_arg(const std::string& arg);

/// {"stamp", "persons":[{"id","views","joints":[[x,y,z]|null…]}], "feedback":[{"camera","persons","occluded"}]}
nlohmann::json result_line(const pose3d::PoseFrameResult& r);

}  // namespace edgescene::runtime
