#pragma once
// The finite points of a cloud grouped by position (private to search/): searches index each
// distinct position once, so n copies of one point cost one candidate, not n.
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace cloudforge::search::detail {

// Positions in order of their smallest id; position u holds ids[begin[u] .. begin[u + 1]),
// ascending. Equal means equal as floats (-0 = +0), which gives equal distances to any query.
struct DistinctPositions {
  std::vector<std::uint32_t> first;  // smallest id of each position (whose coordinates it has)
  std::vector<std::uint32_t> begin;  // one per position, then ids.size()
  std::vector<std::uint32_t> ids;

  std::size_t size() const { return first.size(); }
  std::uint32_t copies(std::size_t u) const { return begin[u + 1] - begin[u]; }
  bool has_copies() const { return ids.size() != first.size(); }
};

// O(n) expected (hashing). Non-finite points are left out.
DistinctPositions group_positions(std::span<const Eigen::Vector3f> points);

}  // namespace cloudforge::search::detail
