#pragma once
// N-camera approximate-time grouping of per-camera pose lists (docs/reference/original-system.md §4.1
// "Synchronisation").
//
// Each camera's messages queue up. A set is emitted when every camera has a message newer than the
// last set, or when the newest queued message is `max_wait` ahead of the oldest one (a silent or
// dead sensor must not stall the others). The newest first-in-queue stamp is the pivot; each camera
// contributes its queued message closest to the pivot, and a view older than `max_offset` relative to
// the pivot is replaced by an empty list (its stamp kept), as the original does.
#include <deque>
#include <optional>
#include <vector>

#include "backend/pose3d/frame_set.hpp"

namespace edgescene::pose3d {

struct SyncOptions {
  double max_offset = 0.120;  ///< s: views older than this relative to the pivot are emptied (original)
  double max_wait = 0.100;    ///< s: emit without the missing cameras once the queue spans this long
  int max_queue = 8;          ///< per-camera queue bound (oldest dropped and counted)
};

class FrameSync {
 public:
  FrameSync(int num_cameras, SyncOptions options = {});

  /// Adds one camera's view (rig index). Returns a complete set when one is due.
  std::optional<FrameSet> push(int camera, const PoseView& view);

  long dropped_late() const { return dropped_late_; }  ///< older than the last emitted pivot
  long dropped_overflow() const { return dropped_overflow_; }

 private:
  std::optional<FrameSet> emit();
  SyncOptions o_;
  std::vector<std::deque<PoseView>> queues_;
  Stamp last_pivot_ = 0;
  bool emitted_ = false;
  long dropped_late_ = 0, dropped_overflow_ = 0;
};

}  // namespace edgescene::pose3d
