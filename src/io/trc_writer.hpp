#pragma once
// OpenSim marker trajectories (.trc, the text format Pose2Sim writes and OpenSim's TRCFileAdapter
// reads): five header lines — PathFileType 4, the DataRate … OrigNumFrames names and values, the
// marker names (Frame#, Time, one name per three columns), X1 Y1 Z1 … — then one tab-separated row per
// frame. A marker missing in a frame is an empty cell.
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace edgescene::io {

struct TrcRow {
  long frame = 1;                                       ///< Frame# (1-based in TRC files)
  double time_s = 0;                                    ///< Time
  std::vector<std::optional<Eigen::Vector3d>> markers;  ///< one per marker name; nullopt = missing
};

struct TrcOptions {
  double data_rate = 60;  ///< Hz (DataRate, CameraRate, OrigDataRate)
  std::string units = "m";
  /// OpenSim's world is y up; ours is z up. True (default, as Pose2Sim's zup2yup): write a point
  /// (x, y, z) as (y, z, x), a rotation of the axes, so that TRC Y is our up.
  bool y_up = true;
  int decimals = 6;  ///< micrometres in metres
};

/// The file's text. Throws std::invalid_argument when a row's marker count differs from the names'.
std::string trc_text(const std::string& file_name, const std::vector<std::string>& marker_names,
                     const std::vector<TrcRow>& rows, const TrcOptions& options = {});
/// Writes trc_text(path's file name, …) to `path`; throws std::runtime_error "<path>: …" on failure.
void write_trc(const std::filesystem::path& path, const std::vector<std::string>& marker_names,
               const std::vector<TrcRow>& rows, const TrcOptions& options = {});

/// Our world point → the TRC's axes and back (identity when !y_up).
Eigen::Vector3d to_trc_axes(const Eigen::Vector3d& p, bool y_up);
Eigen::Vector3d from_trc_axes(const Eigen::Vector3d& p, bool y_up);

}  // namespace edgescene::io
