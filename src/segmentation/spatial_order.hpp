#pragma once
// The distinct finite points of a cloud copied in Morton (Z-curve) order, so that points near in
// space are near in memory: kd-tree searches over a shuffled cloud (e.g. mesh samples) otherwise
// miss the cache on nearly every point and run many times slower. Coincident points are one
// entry with a multiplicity: 200k copies of one point would otherwise make every radius search
// return all of them (quadratic).
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace cloudforge::segmentation::detail {

struct SpatialCloud {
  static constexpr std::uint32_t kNone = 0xffffffffu;
  std::vector<Eigen::Vector3f> points;  // the distinct finite points, in Morton order
  std::vector<std::uint32_t> original;  // each one's smallest index in the input
  std::vector<std::uint32_t> weight;    // how many input points sit there (>= 1)
  std::vector<std::uint32_t> entry_of;  // per input point: its entry, kNone when not finite
};

// O(n log n) (one sort of 64-bit codes, ties by index, then coordinates within equal codes:
// deterministic); about 40 bytes per point.
SpatialCloud spatially_sorted(std::span<const Eigen::Vector3f> points);

}  // namespace cloudforge::segmentation::detail
