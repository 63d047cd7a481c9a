#pragma once
// A 3D kd-tree over a cloud's finite points (nanoflann inside, hidden behind this interface).
// Build once, query many times; queries are thread-safe.
#include <cstddef>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/search/neighborhood.hpp"

namespace cloudforge {

class KdTree {
 public:
  // Indexes the finite points of `points` (which must outlive the tree), each distinct position
  // once with the ids of its copies, so that repeated points never make a query examine them
  // all. O(n log n).
  explicit KdTree(std::span<const Eigen::Vector3f> points);
  ~KdTree();
  KdTree(const KdTree&) = delete;
  KdTree& operator=(const KdTree&) = delete;

  // Neighbours of `query`, nearest first, ties broken by index so results never depend on the
  // build. A query point that is itself indexed is its own first neighbour (distance 0).
  // O(log n + result) expected, however many copies of a point there are.
  void search(const Eigen::Vector3f& query, const Neighborhood& hood,
              std::vector<Neighbor>& out) const;
  void knn(const Eigen::Vector3f& query, std::size_t k, std::vector<Neighbor>& out) const {
    search(query, Neighborhood::knn(k), out);
  }
  // The points within `radius` of `query` in no particular order (the same order for the same
  // tree and query): for callers that scan them all, saving search()'s sort.
  void within_unsorted(const Eigen::Vector3f& query, float radius,
                       std::vector<Neighbor>& out) const;
  // Every query in parallel; non-finite queries get empty lists. Deterministic.
  NeighborLists search_all(std::span<const Eigen::Vector3f> queries,
                           const Neighborhood& hood) const;
  // Number of indexed (finite) points.
  std::size_t size() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cloudforge
