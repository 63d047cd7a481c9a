#pragma once
// The neighbour types every search shares: one result (Neighbor), one description of what to
// search for (Neighborhood) and many queries' results in one flat array (NeighborLists).
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace cloudforge {

struct Neighbor {
  std::uint32_t index;  // into the points the tree was built from
  float squared_distance;
  bool operator==(const Neighbor&) const = default;
};

// The distance every search reports, computed in this exact order so results are reproducible
// (and comparable with a brute-force reference) to the last bit.
inline float squared_distance(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const float dx = a.x() - b.x(), dy = a.y() - b.y(), dz = a.z() - b.z();
  return dx * dx + dy * dy + dz * dz;
}

// One neighbourhood description for every search: k nearest (radius 0), all within a radius
// (k 0), or hybrid: the k nearest among those within the radius (both set).
struct Neighborhood {
  std::size_t k = 0;  // neighbours wanted; 0 = no count limit
  float radius = 0;   // metres; 0 = no distance limit

  static Neighborhood knn(std::size_t k) { return {k, 0}; }
  static Neighborhood within(float radius) { return {0, radius}; }
  static Neighborhood hybrid(std::size_t k, float radius) { return {k, radius}; }
  // Throws InvalidArgument unless k > 0 or radius > 0 (and radius is finite and not negative).
  void validate() const;
};

// Neighbour lists of many queries in one flat array: the list of query q is
// items[offsets[q] .. offsets[q + 1]).
struct NeighborLists {
  std::vector<std::size_t> offsets{0};
  std::vector<Neighbor> items;

  std::size_t size() const { return offsets.size() - 1; }
  std::span<const Neighbor> of(std::size_t q) const {
    return {items.data() + offsets[q], offsets[q + 1] - offsets[q]};
  }
};

}  // namespace cloudforge
