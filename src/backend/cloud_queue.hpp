#pragma once
// Clouds waiting for the map, bounded per sensor and served round-robin across sensors. When clouds
// arrive faster than the map integrates them, each sensor's newest cloud replaces its older one (counted
// as superseded): the map then sees every sensor at the rate it can integrate, newest data first,
// instead of one FIFO whose oldest entries are dropped and whose heavy senders starve the others.
#include <deque>
#include <map>
#include <optional>
#include <string>

#include "core/semantic_cloud.hpp"

namespace edgescene {

struct CloudQueueOptions {
  /// Clouds kept per sensor. 1: only the newest waits (a map integrates a newer cloud of a sensor in place
  /// of an older one with the same view, so nothing of value is lost by dropping the older one).
  int depth_per_sensor = 1;
};

class CloudQueue {
 public:
  explicit CloudQueue(CloudQueueOptions options = {}) : o_(options) {}
  /// Queues `cloud` behind its sensor's; its sensor's oldest is dropped when over depth_per_sensor.
  /// Returns how many were dropped (0 or 1).
  int push(SemanticCloud cloud);
  /// The oldest waiting cloud of the sensor whose turn it is (sensors take turns in the order their queues
  /// became non-empty), removed from the queue; nullopt when none waits.
  std::optional<SemanticCloud> take();
  bool empty() const { return turns_.empty(); }
  std::size_t size() const { return size_; }
  long superseded() const { return superseded_; }

 private:
  CloudQueueOptions o_;
  std::map<std::string, std::deque<SemanticCloud>> waiting_;
  std::deque<std::string> turns_;  // sensors with a waiting cloud, each once, next first
  std::size_t size_ = 0;
  long superseded_ = 0;
};

}  // namespace edgescene
