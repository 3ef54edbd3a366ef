#pragma once
// Runs the slices of a per-point stage on a few threads (internal to the cloud chain; include only
// from .cpp files). Determinism: the caller splits the work into slices whose outputs are disjoint and
// each computed exactly as the single-threaded loop would, so any thread count gives identical bits.
// Threads are started per call: the stages run for milliseconds, a thread start costs microseconds,
// and a pool would outlive the call (the node builds one cloud a second).
#include <algorithm>
#include <cstddef>
#include <thread>
#include <vector>

namespace edgescene::sensor::cloud {

/// Number of threads to use for `work` items when `requested` were asked for: requested ≤ 0 means the
/// hardware's thread count; never more than one thread per `min_items` items.
inline int thread_count(int requested, std::size_t work, std::size_t min_items = 1024) {
  int t = requested > 0 ? requested : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return static_cast<int>(std::clamp<std::size_t>(work / std::max<std::size_t>(1, min_items), 1, static_cast<std::size_t>(t)));
}

/// fn(s) for s in [0, slices): slice 0 on the calling thread, the others on their own threads.
template <class F>
void run_slices(int slices, F&& fn) {
  std::vector<std::thread> pool;
  pool.reserve(std::max(0, slices - 1));
  for (int s = 1; s < slices; ++s) pool.emplace_back([&fn, s] { fn(s); });
  if (slices > 0) fn(0);
  for (std::thread& t : pool) t.join();
}

}  // namespace edgescene::sensor::cloud
