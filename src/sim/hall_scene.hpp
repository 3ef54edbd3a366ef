#pragma once
// The simulated building: an axis-aligned hall (floor, ceiling, four walls) with furniture and
// building elements as labelled boxes, the walking lanes people use, and objects that move during a
// run. Described by a YAML scene file (docs/simulation.md "Scene file"); the embedded default is the
// paper's setting: a hall of about 12 × 22 m with tables, chairs, shelves, screens, doors, windows.
//
// World frame: z up, floor z = 0, the hall spans [0, size.x] × [0, size.y] × [0, size.z].
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "sim/room_depth.hpp"  // Box

namespace edgescene::sim {

/// One box of the scene. Objects sharing a name (a chair's seat and backrest) move together.
struct SceneObject {
  std::string name;
  Box box;
};

/// A chair people can sit on: the seat centre on the floor plane and the direction the sitter faces.
struct Seat {
  std::string chair;          ///< object name
  Eigen::Vector2d position;   ///< seat centre (x, y)
  Eigen::Vector2d facing;     ///< unit, axis-aligned
  double seat_height = 0.45;  ///< m
};

/// An object displaced at a moment of the run (the paper's "moved objects disappear" case).
struct ObjectMove {
  std::string object;
  double at_s = 0;                                   ///< seconds after the start of the run
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< metres
};

struct HallScene {
  Eigen::Vector3d size{12, 22, 4};  ///< hall inside (m)
  std::vector<SceneObject> objects;
  std::vector<Seat> seats;
  std::vector<ObjectMove> moves;
  std::vector<double> lanes_x;  ///< walking lanes parallel to y at these x (m)
  std::vector<double> lanes_y;  ///< walking lanes parallel to x at these y (m)

  /// The boxes at time t (moves applied once t ≥ at_s).
  std::vector<Box> boxes_at(double t) const;
  /// Boxes of one object (all its parts) at time t; empty when there is no such object.
  std::vector<Box> object_boxes(const std::string& name, double t) const;
  /// Number of moves that have happened by time t (the static geometry changes when it does).
  int moves_done(double t) const;
};

/// The default hall as YAML text (the file config/hall.yaml carries the same content).
const std::string& default_hall_yaml();
/// Parses a scene file; `source` names it in errors (std::runtime_error "<source>: <problem>").
HallScene parse_hall_scene(const std::string& yaml_text, const std::string& source = "scene");
HallScene load_hall_scene(const std::filesystem::path& path);
HallScene default_hall();

/// Class of the scene surface nearest to a point, when one lies within `tolerance` m: room surfaces
/// (floor, ceiling, walls) and object boxes at time t. All classes within tolerance are written to
/// `candidates` when given (a voxel at a table leg on the floor is correct as either). −1 if none.
int surface_class_near(const HallScene& scene, const Eigen::Vector3d& p, double t, double tolerance,
                       std::vector<int>* candidates = nullptr);

struct PriorPointsOptions {
  double spacing = 0.05;  ///< m between samples; half the map's 10 cm voxels, so every voxel gets points
};

/// The prior map of the empty building (paper §3.3: floor plan / CAD of walls, floor, ceiling, doors,
/// windows): points sampled on the room surfaces and on the door and window boxes, with their
/// classes. Furniture is not part of the building and is left to the sensors.
void prior_points(const HallScene& scene, std::vector<Eigen::Vector3f>& points, std::vector<int>& labels,
                  const PriorPointsOptions& options = {});

}  // namespace edgescene::sim
