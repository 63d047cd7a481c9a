#include "cloudforge/search/organized.hpp"

#include "search/batch_neighbors.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"

namespace cloudforge {
namespace {

void check_organized(const PointCloud& cloud) {
  if (!cloud.is_organized()) {
    throw InvalidArgument("cloud", "is not organized (height " + std::to_string(cloud.height) +
                                       "): pixel windows need height > 1");
  }
  if (static_cast<std::size_t>(cloud.width) * cloud.height != cloud.size()) {
    throw InvalidArgument("cloud", "width * height (" + std::to_string(cloud.width) + " x " +
                                       std::to_string(cloud.height) + ") does not match its " +
                                       std::to_string(cloud.size()) + " points");
  }
}

// Unchecked search of one pixel's window.
void window_search(const PointCloud& cloud, std::size_t index, const OrganizedNeighborhood& hood,
                   std::vector<Neighbor>& out) {
  out.clear();
  const Eigen::Vector3f& q = cloud.points[index];
  if (!q.allFinite()) return;
  const std::size_t w = cloud.width, h = cloud.height;
  const std::size_t row = index / w, col = index % w;
  const std::size_t r = hood.half_window;
  const std::size_t r0 = row >= r ? row - r : 0, r1 = std::min(h - 1, row + r);
  const std::size_t c0 = col >= r ? col - r : 0, c1 = std::min(w - 1, col + r);
  const bool limited = hood.radius > 0;
  const float r2 = hood.radius * hood.radius;
  for (std::size_t y = r0; y <= r1; ++y) {
    for (std::size_t x = c0; x <= c1; ++x) {
      const std::size_t i = y * w + x;
      const Eigen::Vector3f& p = cloud.points[i];
      if (!p.allFinite()) continue;
      const float d = squared_distance(p, q);
      if (limited && d > r2) continue;
      out.push_back({static_cast<std::uint32_t>(i), d});
    }
  }
  std::sort(out.begin(), out.end(), [](const Neighbor& a, const Neighbor& b) {
    return a.squared_distance != b.squared_distance ? a.squared_distance < b.squared_distance
                                                    : a.index < b.index;
  });
}

}  // namespace

void OrganizedNeighborhood::validate() const {
  if (!(radius >= 0) || !std::isfinite(radius)) {
    throw InvalidArgument("radius", "must be a finite distance >= 0 (metres; 0 = no limit)");
  }
}

void organized_neighbors(const PointCloud& cloud, std::size_t index,
                         const OrganizedNeighborhood& hood, std::vector<Neighbor>& out) {
  hood.validate();
  check_organized(cloud);
  if (index >= cloud.size()) {
    throw InvalidArgument("index", std::to_string(index) + " is out of range (cloud has " +
                                       std::to_string(cloud.size()) + " points)");
  }
  window_search(cloud, index, hood, out);
}

NeighborLists organized_neighbors_all(const PointCloud& cloud, const OrganizedNeighborhood& hood) {
  hood.validate();
  check_organized(cloud);
  return search::detail::batch_neighbors(
      cloud.size(), 4096,
      [&](std::size_t q, std::vector<Neighbor>& found) { window_search(cloud, q, hood, found); });
}

}  // namespace cloudforge
