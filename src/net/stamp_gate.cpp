#include "net/stamp_gate.hpp"

#include <algorithm>

namespace edgescene::net {

StampVerdict StampGate::check(const std::string& stream, Stamp stamp, Stamp now, bool own_clock) {
  if (!o_.enabled) return StampVerdict::kAccepted;
  const double offset = to_seconds(stamp - now);
  if (offset > o_.max_lead_s) return StampVerdict::kTooFarAhead;
  if (offset < -o_.max_lag_s) return StampVerdict::kTooFarBehind;
  if (!own_clock) return StampVerdict::kAccepted;
  auto it = streams_.find(stream);
  if (it == streams_.end()) {
    streams_.emplace(stream, Stream{offset, now});  // first message: only the absolute bound applies
    return StampVerdict::kAccepted;
  }
  Stream& s = it->second;
  const double decayed = s.offset_s - o_.offset_decay * std::max(0.0, to_seconds(now - s.updated));
  // Ahead of its own clock *and* of the backend's: a stream whose first messages came in behind (a late
  // start, a backlog) must not lock itself out when it catches up, and no honest synchronised stamp is
  // ahead of the backend's clock. So the bound is max_jump_ahead_s above the larger of the two.
  if (offset > std::max(decayed, 0.0) + o_.max_jump_ahead_s) {
    const bool agrees =
        s.rejected_run > 0 && std::max(s.run_max_s, offset) - std::min(s.run_min_s, offset) <= o_.max_jump_ahead_s;
    if (!agrees) s.rejected_run = 0, s.run_min_s = s.run_max_s = offset;  // a new run starts here
    s.run_min_s = std::min(s.run_min_s, offset);
    s.run_max_s = std::max(s.run_max_s, offset);
    if (++s.rejected_run < o_.reanchor_after) return StampVerdict::kJumpedAhead;
    s.offset_s = s.run_max_s;  // consistent for long enough: this is the stream's clock now
    s.updated = now;
    s.rejected_run = 0;
    return StampVerdict::kAccepted;
  }
  s.rejected_run = 0;
  s.offset_s = std::max(decayed, offset);
  s.updated = now;
  return StampVerdict::kAccepted;
}

double StampGate::offset_s(const std::string& stream) const {
  auto it = streams_.find(stream);
  return it == streams_.end() ? 0.0 : it->second.offset_s;
}

}  // namespace edgescene::net
