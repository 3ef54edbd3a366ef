#include "runtime/realtime.hpp"

#include <sched.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace edgescene::runtime {

bool set_realtime_scheduling(int priority, std::string* error) {
  const int lo = sched_get_priority_min(SCHED_FIFO), hi = sched_get_priority_max(SCHED_FIFO);
  if (priority < lo || priority > hi) {
    if (error)
      *error = "real-time priority " + std::to_string(priority) + " is outside " + std::to_string(lo) + ".." +
               std::to_string(hi);
    return false;
  }
  sched_param p{};
  p.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &p) != 0) {
    const int e = errno;
    if (error) {
      *error = std::string("SCHED_FIFO refused: ") + std::strerror(e);
      if (e == EPERM)
        *error += " (needs root, CAP_SYS_NICE or an RLIMIT_RTPRIO of at least " + std::to_string(priority) + ")";
    }
    return false;
  }
  return true;
}

void apply_realtime_option(int priority, const std::string& command) {
  if (priority == 0) return;
  std::string error;
  if (!set_realtime_scheduling(priority, &error)) throw std::runtime_error(command + ": --realtime: " + error);
}

}  // namespace edgescene::runtime
