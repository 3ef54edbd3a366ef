#pragma once
// Matching a fused person to a true one: the mean distance over the COCO-17 joints valid in both (the
// joints the sensors observe), and the distance beyond which the two are no match.
#include "core/person.hpp"

namespace edgescene::eval {

/// A fused person farther than this (mean over the shared COCO-17 joints) from every true person is
/// no match: half a body width, far above any tracking error and below the spacing of two people.
constexpr double kPersonMatchDistance = 0.5;  // m

/// Mean distance in metres over the COCO-17 joints valid in both; +inf when they share none.
double coco_mean_distance(const Person3D& a, const Person3D& b);

}  // namespace edgescene::eval
