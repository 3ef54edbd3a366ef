// The per-sensor cloud queue: the newest cloud of each sensor waits (older ones counted as superseded)
// and sensors take turns, so a sensor that sends much cannot starve the others.
#include <gtest/gtest.h>

#include <map>

#include "backend/cloud_queue.hpp"

namespace edgescene {
namespace {

SemanticCloud cloud(const std::string& id, Stamp stamp) {
  SemanticCloud c;
  c.sensor_id = id;
  c.stamp = stamp;
  return c;
}

TEST(CloudQueue, KeepsEachSensorsNewestAndCountsTheSuperseded) {
  CloudQueue q;
  EXPECT_EQ(q.push(cloud("a", 1)), 0);
  EXPECT_EQ(q.push(cloud("a", 2)), 1);
  EXPECT_EQ(q.push(cloud("a", 3)), 1);
  EXPECT_EQ(q.size(), 1u);
  EXPECT_EQ(q.superseded(), 2);
  const auto c = q.take();
  ASSERT_TRUE(c);
  EXPECT_EQ(c->stamp, 3);
  EXPECT_FALSE(q.take());
  EXPECT_TRUE(q.empty());
}

TEST(CloudQueue, SensorsTakeTurnsWhateverTheirRates) {
  CloudQueueOptions o;
  o.depth_per_sensor = 2;
  CloudQueue q(o);
  std::map<std::string, int> taken;
  // "busy" sends 10 clouds for every one of the others; the map takes one cloud per push round.
  for (int round = 0; round < 300; ++round) {
    for (int k = 0; k < 10; ++k) q.push(cloud("busy", round * 10 + k));
    if (round % 10 == 0)
      for (const char* id : {"a", "b", "c"}) q.push(cloud(id, round));
    if (auto c = q.take()) ++taken[c->sensor_id];
  }
  while (auto c = q.take()) ++taken[c->sensor_id];
  for (const char* id : {"a", "b", "c"})
    EXPECT_EQ(taken[id], 30) << id << ": every cloud of a slow sensor reaches the map";
  EXPECT_GE(taken["busy"], 200);
  EXPECT_TRUE(q.empty());
  EXPECT_EQ(taken["busy"] + q.superseded(), 3000);
}

}  // namespace
}  // namespace edgescene
