// SensorModels owns the node's networks through interfaces declared only forward in sensor_node.hpp.
#include "sensor/person_detector.hpp"
#include "sensor/pose_estimator.hpp"
#include "sensor/segmenter.hpp"
#include "sensor/sensor_node.hpp"

namespace edgescene::sensor {

SensorModels::SensorModels() = default;
SensorModels::~SensorModels() = default;
SensorModels::SensorModels(SensorModels&&) noexcept = default;
SensorModels& SensorModels::operator=(SensorModels&&) noexcept = default;

}  // namespace edgescene::sensor
