#pragma once
// The finite points of a cloud copied in Morton (Z-curve) order, so that points near in space
// are near in memory: kd-tree searches over a shuffled cloud (e.g. mesh samples) otherwise miss
// the cache on nearly every point and run many times slower.
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace cloudforge::segmentation::detail {

struct SpatialCloud {
  std::vector<Eigen::Vector3f> points;  // the finite points, in Morton order
  std::vector<std::uint32_t> original;  // each one's index in the input
};

// O(n log n) (one sort of 64-bit codes, ties by index: deterministic); 28 bytes per finite point.
SpatialCloud spatially_sorted(std::span<const Eigen::Vector3f> points);

}  // namespace cloudforge::segmentation::detail
