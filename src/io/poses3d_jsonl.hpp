#pragma once
// Fused 3D persons as JSON lines, one line per fused frame set:
//   {"frame":k,"stamp_ns":t,"persons":[{"id":n,"joints":[[x,y,z] or null, … 19]}]}
// metres, world frame, the backend's joint order (core/skeleton.hpp joint_name). Written by
// `backend --poses-out` and `mocap`; read back by tests and the comparison (poses3d_compare.hpp).
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "core/person.hpp"

namespace edgescene::io {

/// One line, without the newline. Invalid joints (conf 0) are null.
std::string poses3d_line(long frame, Stamp stamp, const std::vector<Person3D>& persons);

/// Appends lines to a file, numbering the frames from 0.
class Poses3dWriter {
 public:
  explicit Poses3dWriter(const std::filesystem::path& file);  ///< throws std::runtime_error when it cannot write
  void write(Stamp stamp, const std::vector<Person3D>& persons);
  long frames() const { return frame_; }

 private:
  std::ofstream out_;
  long frame_ = 0;
};

struct Poses3dFrame {
  long frame = 0;
  Stamp stamp = 0;
  struct Person {
    int id = -1;
    std::vector<std::optional<Eigen::Vector3d>> joints;
  };
  std::vector<Person> persons;
};

/// Reads a file written as above. Throws std::runtime_error naming the file and line on a bad line.
std::vector<Poses3dFrame> read_poses3d(const std::filesystem::path& file);

}  // namespace edgescene::io
