#pragma once
// Pose2Sim's own 3D result (TRC, one file per participant) as persons in the calibration's world
// frame: TRC is Y up for OpenSim, so a TRC point (X, Y, Z) is world (Z, X, Y) (z up; the demo
// folder's README). Only the markers that are our joints are kept: hips, knees, ankles, shoulders,
// elbows, wrists and the nose (Pose2Sim's "Neck" is BODY_25B's upper neck, not our shoulder midpoint).
#include <filesystem>
#include <vector>

#include "core/person.hpp"
#include "eval/datasets/trc_reader.hpp"

namespace edgescene::eval {

/// One Person3D per TRC frame (in file order), metres.
std::vector<Person3D> pose2sim_trc_persons(const TrcData& trc);

/// The `*.trc` files of `dir`, sorted by name (empty when the folder is absent).
std::vector<std::filesystem::path> list_trc_files(const std::filesystem::path& dir);

}  // namespace edgescene::eval
