#pragma once
// A 3D kd-tree over a cloud's finite points (nanoflann inside, hidden behind this interface).
// Build once, query many times; queries are thread-safe.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace cloudforge {

struct Neighbor {
  std::uint32_t index;  // into the points the tree was built from
  float squared_distance;
};

class KdTree {
 public:
  // Indexes the finite points of `points` (which must outlive the tree). O(n log n).
  explicit KdTree(std::span<const Eigen::Vector3f> points);
  ~KdTree();
  KdTree(const KdTree&) = delete;
  KdTree& operator=(const KdTree&) = delete;

  // The k nearest indexed points to `query`, nearest first (fewer when the tree is smaller).
  // Ties are broken by index so results do not depend on the build. O(log n + k) expected.
  void knn(const Eigen::Vector3f& query, std::size_t k, std::vector<Neighbor>& out) const;
  // Number of indexed (finite) points.
  std::size_t size() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cloudforge
