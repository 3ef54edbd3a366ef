#pragma once
// Runs the slices of a per-point stage on a few threads (internal to the cloud chain; include only
// from .cpp files). Determinism: the caller splits the work into slices whose outputs are disjoint and
// each computed exactly as the single-threaded loop would, so any thread count gives identical bits.
//
// Without a pool, threads are started per call. The chain (build_semantic_cloud) opens a SlicePool for
// its whole run instead: its helpers are started once and take each stage's slices within
// microseconds, where a thread start here costs 50 µs at the median and 0.2–0.3 ms at the 99th
// percentile, and the stage waits for the slowest slice. The pool lives only as long as the call: the
// node builds one cloud a second, and idle threads would outlive it for nothing.
#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

namespace edgescene::sensor::cloud {

/// Number of threads to use for `work` items when `requested` were asked for: requested ≤ 0 means the
/// hardware's thread count; never more than one thread per `min_items` items.
inline int thread_count(int requested, std::size_t work, std::size_t min_items = 1024) {
  int t = requested > 0 ? requested : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return static_cast<int>(
      std::clamp<std::size_t>(work / std::max<std::size_t>(1, min_items), 1, static_cast<std::size_t>(t)));
}

/// Helper threads that run slices 1 … n − 1 of each run() call while the caller runs slice 0. While a
/// pool is open (SlicePool::Scope) on a thread, run_slices on that thread uses it.
class SlicePool {
 public:
  explicit SlicePool(int helpers) {
    for (int h = 0; h < helpers; ++h) threads_.emplace_back([this, h] { loop(h + 1); });
  }
  SlicePool(const SlicePool&) = delete;
  SlicePool& operator=(const SlicePool&) = delete;
  ~SlicePool() {
    {
      std::lock_guard lock(m_);
      stop_ = true;
      generation_.fetch_add(1, std::memory_order_release);
    }
    wake_.notify_all();
    for (std::thread& t : threads_) t.join();
  }
  int helpers() const { return static_cast<int>(threads_.size()); }

  /// fn(s) for s in [0, slices), slices ≤ helpers() + 1; fn(0) on the calling thread. Rethrows the
  /// first exception of a slice after all slices ended.
  void run(int slices, const std::function<void(int)>& fn) {
    {
      std::lock_guard lock(m_);
      fn_ = &fn;
      slices_ = slices;
      pending_.store(slices - 1, std::memory_order_relaxed);
      generation_.fetch_add(1, std::memory_order_release);
    }
    wake_.notify_all();
    try {
      fn(0);
    } catch (...) {
      record(std::current_exception());
    }
    // The helpers' slices take as long as this one: a short spin, then sleep.
    for (int i = 0; i < kSpin && pending_.load(std::memory_order_acquire) > 0; ++i) std::this_thread::yield();
    std::unique_lock lock(m_);
    done_.wait(lock, [&] { return pending_.load(std::memory_order_acquire) == 0; });
    fn_ = nullptr;
    if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
  }

  /// Opens `pool` for run_slices on this thread until the scope ends (null: none).
  class Scope {
   public:
    explicit Scope(SlicePool* pool) : previous_(std::exchange(current(), pool)) {}
    ~Scope() { current() = previous_; }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    SlicePool* previous_;
  };
  static SlicePool*& current() {
    thread_local SlicePool* pool = nullptr;
    return pool;
  }

 private:
  // Yields before sleeping: 200 take ≈ 0.25 ms on this VM (1.25 µs each, measured), longer than the
  // serial steps between the chain's stages (the ground band: 0.05–0.07 ms in bench cloud) and short
  // enough not to hold a core that CNNs could use. 2000 gave the same chain times.
  static constexpr int kSpin = 200;

  void record(std::exception_ptr e) {
    std::lock_guard lock(m_);
    if (!error_) error_ = e;
  }
  void loop(int index) {
    std::uint64_t seen = 0;
    for (;;) {
      // Spin on the generation first (the next stage is usually a few hundred µs away), then sleep.
      for (int i = 0; i < kSpin && generation_.load(std::memory_order_acquire) == seen; ++i) std::this_thread::yield();
      const std::function<void(int)>* fn = nullptr;
      int slices = 0;
      {
        std::unique_lock lock(m_);
        wake_.wait(lock, [&] { return generation_.load(std::memory_order_acquire) != seen; });
        seen = generation_.load(std::memory_order_acquire);
        if (stop_) return;
        fn = fn_;
        slices = slices_;
      }
      if (index >= slices) continue;  // this run needs fewer slices
      try {
        (*fn)(index);
      } catch (...) {
        record(std::current_exception());
      }
      if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
        std::lock_guard lock(m_);  // the caller checks pending_ under the lock before it sleeps
        done_.notify_all();
      }
    }
  }

  std::vector<std::thread> threads_;
  std::mutex m_;
  std::condition_variable wake_, done_;
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<int> pending_{0};
  const std::function<void(int)>* fn_ = nullptr;
  int slices_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

/// fn(s) for s in [0, slices): slice 0 on the calling thread, the others on the open SlicePool's
/// helpers, or on threads of their own when none is open or it has too few.
template <class F>
void run_slices(int slices, F&& fn) {
  if (slices <= 1) {
    if (slices == 1) fn(0);
    return;
  }
  if (SlicePool* pool = SlicePool::current(); pool && slices - 1 <= pool->helpers()) {
    pool->run(slices, std::function<void(int)>(std::ref(fn)));
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(std::max(0, slices - 1));
  for (int s = 1; s < slices; ++s) pool.emplace_back([&fn, s] { fn(s); });
  fn(0);
  for (std::thread& t : pool) t.join();
}

}  // namespace edgescene::sensor::cloud
