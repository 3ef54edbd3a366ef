#pragma once
// What a sensor node consumes: a camera frame (the CNN path) or, from the simulator, the network
// outputs of that frame at the heatmap stage (the rest of the sensor path is the same code).
#include <string>
#include <vector>

#include "core/image.hpp"
#include "core/stamp.hpp"
#include "sensor/class_logits.hpp"
#include "sensor/detection.hpp"
#include "sensor/joint_heatmaps.hpp"

namespace edgescene::sensor {

struct SensorFrame {
  std::string camera_id;
  Stamp stamp = 0;
  ImageU8 rgb;       ///< 3 channels, RGB order
  DepthImage depth;  ///< aligned to rgb (same size), metres; empty for RGB-only sensors
  ImageU8 thermal;   ///< 1 channel, 8-bit; empty when the sensor has none
};

/// One frame at the heatmap stage: what the CNNs produced, handed to the sensor's own decoding,
/// feedback fusion, 2.5D lifting and semantic point cloud.
struct HeatmapFrame {
  std::string camera_id;
  Stamp stamp = 0;
  std::vector<JointHeatmaps> persons;  ///< one per person crop (detector or keypoint-tracked box)
  Detections objects;                  ///< non-person detections (for the semantic cloud's box fusion)
  DepthImage depth;                    ///< aligned colour-image depth (m); empty = RGB-only
  ClassLogits segmentation;            ///< empty unless a cloud is due this frame
  int image_width = 0, image_height = 0;
};

}  // namespace edgescene::sensor
