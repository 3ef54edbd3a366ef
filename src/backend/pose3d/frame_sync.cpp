#include "backend/pose3d/frame_sync.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>

namespace edgescene::pose3d {

FrameSync::FrameSync(int num_cameras, SyncOptions options) : o_(options), queues_(num_cameras) {}

std::optional<FrameSet> FrameSync::push(int camera, const PoseView& view) {
  if (camera < 0 || camera >= static_cast<int>(queues_.size())) return std::nullopt;
  if (emitted_ && view.stamp <= last_pivot_) {
    ++dropped_late_;
    return std::nullopt;
  }
  auto& q = queues_[camera];
  q.push_back(view);
  if (static_cast<int>(q.size()) > o_.max_queue) {
    q.pop_front();
    ++dropped_overflow_;
  }
  bool all = true;
  Stamp oldest = std::numeric_limits<Stamp>::max(), newest = std::numeric_limits<Stamp>::min();
  for (const auto& c : queues_) {
    if (c.empty()) {
      all = false;
      continue;
    }
    oldest = std::min(oldest, c.front().stamp);
    newest = std::max(newest, c.back().stamp);
  }
  if (all || (oldest != std::numeric_limits<Stamp>::max() && to_seconds(newest - oldest) > o_.max_wait)) return emit();
  return std::nullopt;
}

std::optional<FrameSet> FrameSync::emit() {
  // Pivot: the newest of the cameras' oldest queued stamps — the earliest moment all present cameras
  // have caught up to.
  Stamp pivot = std::numeric_limits<Stamp>::min();
  for (const auto& c : queues_)
    if (!c.empty()) pivot = std::max(pivot, c.front().stamp);
  if (pivot == std::numeric_limits<Stamp>::min()) return std::nullopt;
  FrameSet set;
  set.stamp = pivot;
  set.views.resize(queues_.size());
  for (std::size_t i = 0; i < queues_.size(); ++i) {
    auto& q = queues_[i];
    // Closest to the pivot among messages not newer than it (plus a message at most max_offset newer:
    // a view just after the pivot belongs to this set too).
    int best = -1;
    Stamp best_d = std::numeric_limits<Stamp>::max();
    for (int k = 0; k < static_cast<int>(q.size()); ++k) {
      const Stamp d = std::llabs(q[k].stamp - pivot);
      if (q[k].stamp > pivot && to_seconds(q[k].stamp - pivot) > o_.max_offset) break;
      if (d < best_d) best_d = d, best = k;
    }
    if (best < 0) continue;  // camera silent: empty view
    set.views[i] = q[best];
    if (to_seconds(pivot - q[best].stamp) > o_.max_offset) set.views[i].persons.clear();
    q.erase(q.begin(), q.begin() + best + 1);
  }
  last_pivot_ = pivot;
  emitted_ = true;
  // Messages at or before the pivot can never join a later set.
  for (auto& q : queues_)
    while (!q.empty() && q.front().stamp <= pivot) q.pop_front();
  return set;
}

}  // namespace edgescene::pose3d
