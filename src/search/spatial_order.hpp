#pragma once
// Internal to the library: an ordering of a cloud's finite points along a space-filling curve, so
// that a kd-tree built over the reordered points and queried in that order touches memory that is
// near in space (a large win on clouds stored in random order, none lost on scan-ordered ones).
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace cloudforge::search::detail {

// Positions in `points` of its finite points, sorted by the Morton (Z-order) code of a 1024^3 grid
// over their bounding box, ties by position. Deterministic; O(n): three radix passes.
std::vector<std::uint32_t> spatial_order(std::span<const Eigen::Vector3f> points);

}  // namespace cloudforge::search::detail
