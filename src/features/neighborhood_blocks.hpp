#pragma once
// Private to features/: the neighbourhoods of every finite point, block by block in a spatially
// coherent order, from the fastest search for the neighbourhood asked for: kNN and hybrid ones from
// AllPointsKnn (hybrid = the k nearest cut at the radius, as KdTree::search defines it), radius
// ones from a KdTree queried in Morton order.
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/search/all_points_knn.hpp"
#include "cloudforge/search/kdtree.hpp"

namespace cloudforge::features::detail {

class NeighborhoodBlocks {
 public:
  NeighborhoodBlocks(std::span<const Eigen::Vector3f> points, const Neighborhood& hood);
  // Number of finite points, each visited once.
  std::size_t size() const { return size_; }
  // The lists of the ordered points [begin, end), in parallel; ids[q] = the point of list q.
  NeighborLists block(std::size_t begin, std::size_t end, std::vector<std::uint32_t>& ids) const;

 private:
  std::span<const Eigen::Vector3f> points_;
  Neighborhood hood_;
  std::size_t size_ = 0;
  std::unique_ptr<AllPointsKnn> knn_;  // when hood.k > 0
  std::unique_ptr<KdTree> tree_;       // radius-only neighbourhoods
  std::vector<std::uint32_t> order_;   // the finite points in Morton order (with tree_)
};

}  // namespace cloudforge::features::detail
