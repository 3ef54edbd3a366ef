#include "sensor/cloud/parallel.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

namespace edgescene::sensor::cloud {
namespace {

TEST(SlicePool, RunsEverySliceOnceOnItsHelpersAndTheCaller) {
  SlicePool pool(3);
  EXPECT_EQ(pool.helpers(), 3);
  const SlicePool::Scope scope(&pool);
  const auto caller = std::this_thread::get_id();
  for (int round = 0; round < 200; ++round) {  // back-to-back runs: no slice lost or run twice
    const int slices = 1 + round % 4;
    std::vector<std::atomic<int>> ran(4);
    std::vector<std::thread::id> who(4);
    run_slices(slices, [&](int s) {
      ran[s].fetch_add(1);
      who[s] = std::this_thread::get_id();
    });
    for (int s = 0; s < 4; ++s) EXPECT_EQ(ran[s].load(), s < slices ? 1 : 0) << "round " << round << " slice " << s;
    EXPECT_EQ(who[0], caller);
    std::set<std::thread::id> distinct(who.begin(), who.begin() + slices);
    EXPECT_EQ(static_cast<int>(distinct.size()), slices);
  }
}

TEST(SlicePool, ASlicesExceptionReachesTheCallerAndThePoolGoesOn) {
  SlicePool pool(1);
  const SlicePool::Scope scope(&pool);
  EXPECT_THROW(run_slices(2,
                          [](int s) {
                            if (s == 1) throw std::runtime_error("slice 1");
                          }),
               std::runtime_error);
  int sum = 0;
  std::atomic<int> other{0};
  run_slices(2, [&](int s) { s == 0 ? void(sum += 1) : void(other += 2); });
  EXPECT_EQ(sum + other.load(), 3);
}

TEST(SlicePool, MoreSlicesThanHelpersOrNoPoolStartThreads) {
  std::atomic<int> ran{0};
  run_slices(3, [&](int) { ++ran; });  // no pool open
  EXPECT_EQ(ran.load(), 3);
  SlicePool pool(1);
  const SlicePool::Scope scope(&pool);
  ran = 0;
  run_slices(4, [&](int) { ++ran; });  // 3 helpers needed, the pool has 1
  EXPECT_EQ(ran.load(), 4);
  {
    const SlicePool::Scope none(nullptr);
    EXPECT_EQ(SlicePool::current(), nullptr);
  }
  EXPECT_EQ(SlicePool::current(), &pool);
}

}  // namespace
}  // namespace edgescene::sensor::cloud
