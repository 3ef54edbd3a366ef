#pragma once
// The perception noise model of a virtual smart edge sensor: what its 2D pose network would report
// for a person whose true 3D joints are known.
#include <optional>
#include <random>

#include "core/camera.hpp"
#include "core/person.hpp"

namespace edgescene::sim {

struct DetectionOptions {
  double pixel_sigma = 3.0;           ///< px per axis; ≈ 1.5 % of a 200 px tall person (assumed, top-down 2D nets)
  double miss_probability = 0.05;     ///< per visible joint: missed or below the detector threshold (assumed)
  int min_valid_joints = 9;           ///< fewer reported joints: the person is not reported (the backend
                                      ///< pre-filter drops ≤ 8 anyway, docs/reference/original-system.md §4.1)
  double false_positive_rate = 0.02;  ///< expected false persons per view and frame (Poisson; assumed)
  double conf_min = 0.3;              ///< confidences lie in (conf_min, conf_max]: the sensors send joints
  double conf_max = 1.0;  ///< above the 0.30 triangulation threshold (docs/reference/original-system.md §4.1)
  double false_positive_conf_max = 0.7;  ///< false persons come with weaker joints
  double stamp_jitter_ms = 3.0;          ///< σ of a view's stamp around the frame time (camera trigger, NTP)
  double min_depth = 0.1;                ///< m; joints closer to the camera plane are not imaged
  double depth_sigma = 0.08;             ///< m; keypoint depth noise of RGB-D cameras (D455 at 3–5 m, assumed)
  bool derived_joints = false;           ///< also report Neck and MidHip (OpenPose-like); COCO-17 sensors do not
};

/// One true person seen by `camera`: each joint projected with the camera's full model (distortion
/// included), dropped when behind the camera or outside the image, missed with miss_probability,
/// otherwise perturbed by N(0, σ²) per axis and reported with covariance σ²·I and a confidence
/// uniform in (conf_min, conf_hi]. RGB-D cameras also report the joint's camera depth + N(0, depth_σ²).
/// nullopt when fewer than min_valid_joints joints are reported.
std::optional<Person2D> detect_person(const Camera& camera, const Person3D& person, const DetectionOptions& options,
                                      std::mt19937_64& rng, double conf_hi = 1.0);

/// splitmix64: decorrelates seeds so that every (seed, frame) pair has its own random stream.
std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t salt);

}  // namespace edgescene::sim
