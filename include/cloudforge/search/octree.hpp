#pragma once
// An octree over a cloud's finite points: a bounding cube split into octants while a node holds
// too many points (or while a caller's test says so). Nodes live in one flat vector, level by
// level; every node's points are one contiguous range of point_indices(), so the leaves list
// every finite point exactly once. Drives level-of-detail views and adaptive sampling.
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/search/kdtree.hpp"

namespace cloudforge {

struct OctreeOptions {
  std::size_t max_points_per_leaf = 32;  // points; a node holding more is split
  float min_cell_size = 0;               // metres; a node whose edge is <= this is never split
  std::size_t max_depth = 21;            // levels below the root, 0..21 (stops duplicates)
};

struct OctreeNode {
  static constexpr std::uint32_t kNone = 0xffffffffu;

  Eigen::Vector3d min = Eigen::Vector3d::Zero();  // metres, the cube's lowest corner
  double size = 0;                                // metres, the cube's edge
  std::uint32_t depth = 0;                        // 0 at the root
  std::uint32_t parent = kNone;
  // Child node per octant (bit 0: upper x half, bit 1: upper y, bit 2: upper z); kNone where
  // that octant holds no point or the node is a leaf.
  std::array<std::uint32_t, 8> children{kNone, kNone, kNone, kNone, kNone, kNone, kNone, kNone};
  std::uint32_t begin = 0, end = 0;  // the node's points: Octree::point_indices()[begin, end)
  bool leaf = true;

  std::size_t point_count() const { return end - begin; }
  bool is_leaf() const { return leaf; }
};

class Octree {
 public:
  // Decides whether a node (already allowed to split by depth and min_cell_size) is split, given
  // the indices of its points. Called concurrently for the nodes of one level: must be thread-safe.
  using SplitTest =
      std::function<bool(const OctreeNode& node, std::span<const std::uint32_t> points)>;

  // Splits while a node holds more than max_points_per_leaf points. O(n * depth).
  // Throws InvalidArgument for max_depth > 21, a negative or non-finite min_cell_size, or more
  // than 2^32-2 points. The points must outlive the octree.
  explicit Octree(std::span<const Eigen::Vector3f> points, const OctreeOptions& options = {});
  // Splits while should_split says so (max_points_per_leaf is not consulted).
  Octree(std::span<const Eigen::Vector3f> points, const OctreeOptions& options,
         const SplitTest& should_split);

  // Nodes level by level (root first); within a level in octant (Morton) order. Empty when the
  // cloud has no finite point.
  const std::vector<OctreeNode>& nodes() const { return nodes_; }
  const OctreeNode& node(std::size_t id) const { return nodes_[id]; }
  // Every finite point's index, ordered so that each node's points are contiguous.
  std::span<const std::uint32_t> point_indices() const { return indices_; }
  std::span<const std::uint32_t> points_of(const OctreeNode& n) const {
    return {indices_.data() + n.begin, n.point_count()};
  }
  // Depth of the deepest node (0 for a single leaf or an empty tree).
  std::size_t depth() const { return depth_; }

  // Leaf ids in point order: their ranges tile point_indices() from start to end.
  std::vector<std::uint32_t> leaves() const;
  // Ids of the nodes at exactly `depth`, in Morton order.
  std::vector<std::uint32_t> nodes_at_depth(std::size_t depth) const;
  // A level-of-detail cut: the nodes at `depth` plus the leaves above it, in point order; their
  // ranges cover every point exactly once.
  std::vector<std::uint32_t> cut_at_depth(std::size_t depth) const;

  // Every indexed point within `radius` (metres, inclusive) of `query`, nearest first, ties by
  // index (as KdTree reports them). Throws InvalidArgument unless radius is finite and > 0.
  void radius_search(const Eigen::Vector3f& query, float radius, std::vector<Neighbor>& out) const;

 private:
  void build(const OctreeOptions& options, const SplitTest& should_split);

  std::span<const Eigen::Vector3f> points_;
  std::vector<OctreeNode> nodes_;
  std::vector<std::uint32_t> indices_;
  std::size_t depth_ = 0;
};

}  // namespace cloudforge
