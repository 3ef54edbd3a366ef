#include "backend/cloud_queue.hpp"

#include <algorithm>

namespace edgescene {

int CloudQueue::push(SemanticCloud cloud) {
  auto& q = waiting_[cloud.sensor_id];
  if (q.empty()) turns_.push_back(cloud.sensor_id);
  q.push_back(std::move(cloud));
  ++size_;
  if (static_cast<int>(q.size()) <= std::max(1, o_.depth_per_sensor)) return 0;
  q.pop_front();
  --size_;
  ++superseded_;
  return 1;
}

std::optional<SemanticCloud> CloudQueue::take() {
  if (turns_.empty()) return std::nullopt;
  const std::string id = std::move(turns_.front());
  turns_.pop_front();
  auto it = waiting_.find(id);
  SemanticCloud c = std::move(it->second.front());
  it->second.pop_front();
  --size_;
  if (it->second.empty())
    waiting_.erase(it);
  else
    turns_.push_back(id);  // its next cloud waits for the others' turns
  return c;
}

}  // namespace edgescene
