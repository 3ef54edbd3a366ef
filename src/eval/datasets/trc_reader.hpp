#pragma once
// Reader for OpenSim TRC marker files (tab-separated): header lines `PathFileType …`, the names of
// `DataRate …`, their values, marker names on line 4 (after `Frame#` and `Time`), `X1 Y1 Z1 …` on
// line 5, then one row per frame: frame number, time, x y z per marker. Pose2Sim writes its 3D
// result in this format (Y up for OpenSim, in the file's units).
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace edgescene::eval {

struct TrcFrame {
  int frame = 0;                         ///< the file's Frame#
  double time = 0;                       ///< s
  std::vector<Eigen::Vector3d> markers;  ///< one per marker name; NaN where the file has no value
};

struct TrcData {
  double data_rate = 0;  ///< Hz
  std::string units;     ///< e.g. "m" or "mm"
  std::vector<std::string> marker_names;
  std::vector<TrcFrame> frames;
  /// Index of a marker by name, -1 when absent.
  int marker_index(const std::string& name) const;
};

/// Parses TRC text; `name` appears in errors (a missing header line, a row with too few or
/// non-numeric fields). Empty fields (markers a frame lacks) read as NaN.
TrcData parse_trc(const std::string& text, const std::string& name);
TrcData read_trc(const std::filesystem::path& file);

}  // namespace edgescene::eval
