// LOD tree over the search module's octree: inner nodes keep one point per grid cell of those
// their ancestors left, leaves keep the rest.
#include "cloudforge/viewer/lod_octree.hpp"

#include <algorithm>
#include <cmath>

#include "cloudforge/core/error.hpp"
#include "cloudforge/search/octree.hpp"

namespace cloudforge::viewer {
namespace {

// Grid cells already holding a point of the current node, one bit each.
class CellBitmap {
 public:
  explicit CellBitmap(std::uint32_t resolution)
      : resolution_(resolution),
        words_((std::size_t{resolution} * resolution * resolution + 63) / 64) {}
  void clear() { std::fill(words_.begin(), words_.end(), 0); }
  // Marks the cell; returns true when it was empty.
  bool claim(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
    const std::size_t cell = (std::size_t{z} * resolution_ + y) * resolution_ + x;
    const std::uint64_t bit = std::uint64_t{1} << (cell % 64);
    if (words_[cell / 64] & bit) return false;
    words_[cell / 64] |= bit;
    return true;
  }

 private:
  std::uint32_t resolution_;
  std::vector<std::uint64_t> words_;
};

std::uint32_t cell_of(double coordinate, double origin, double cell_size,
                      std::uint32_t resolution) {
  const double c = std::floor((coordinate - origin) / cell_size);
  if (c <= 0) return 0;
  return std::min(static_cast<std::uint32_t>(c), resolution - 1);
}

}  // namespace

LodTree build_lod_tree(std::span<const Eigen::Vector3f> points, const LodOptions& options) {
  if (options.max_leaf_points == 0) {
    throw InvalidArgument("max_leaf_points", "must be at least 1");
  }
  if (options.grid_resolution < 2 || options.grid_resolution > 1024) {
    throw InvalidArgument("grid_resolution", "must be in [2, 1024]");
  }
  const Octree octree(points, {.max_points_per_leaf = options.max_leaf_points});
  const std::vector<OctreeNode>& onodes = octree.nodes();
  const std::span<const std::uint32_t> order = octree.point_indices();

  // Pass 1, parents before children (the octree stores nodes level by level): each node takes
  // its points from those of its range no ancestor took.
  std::vector<std::uint8_t> taken(points.size(), 0);
  std::vector<std::vector<std::uint32_t>> own(onodes.size());
  CellBitmap cells(options.grid_resolution);
  for (std::size_t id = 0; id < onodes.size(); ++id) {
    const OctreeNode& on = onodes[id];
    std::vector<std::uint32_t>& mine = own[id];
    const double cell_size = on.size / options.grid_resolution;
    if (!on.is_leaf()) cells.clear();
    for (std::uint32_t k = on.begin; k < on.end; ++k) {
      const std::uint32_t p = order[k];
      if (taken[p]) continue;
      if (!on.is_leaf()) {
        const Eigen::Vector3f& q = points[p];
        const std::uint32_t r = options.grid_resolution;
        if (!cells.claim(cell_of(q.x(), on.min.x(), cell_size, r),
                         cell_of(q.y(), on.min.y(), cell_size, r),
                         cell_of(q.z(), on.min.z(), cell_size, r))) {
          continue;
        }
      }
      taken[p] = 1;
      mine.push_back(p);
    }
  }

  // Pass 2, children before parents: drop subtrees whose points all went to ancestors.
  std::vector<std::size_t> subtree(onodes.size(), 0);
  for (std::size_t id = onodes.size(); id-- > 0;) {
    subtree[id] += own[id].size();
    if (onodes[id].parent != OctreeNode::kNone) subtree[onodes[id].parent] += subtree[id];
  }

  // Pass 3: the kept nodes, renumbered in the same level order.
  LodTree tree;
  std::vector<std::uint32_t> new_id(onodes.size(), LodNode::kNone);
  for (std::size_t id = 0; id < onodes.size(); ++id) {
    if (subtree[id] == 0) continue;
    const OctreeNode& on = onodes[id];
    LodNode node;
    node.min = on.min;
    node.size = on.size;
    node.spacing = on.size / options.grid_resolution;
    node.depth = on.depth;
    node.parent = on.parent == OctreeNode::kNone ? LodNode::kNone : new_id[on.parent];
    node.begin = static_cast<std::uint32_t>(tree.indices.size());
    tree.indices.insert(tree.indices.end(), own[id].begin(), own[id].end());
    node.end = static_cast<std::uint32_t>(tree.indices.size());
    new_id[id] = static_cast<std::uint32_t>(tree.nodes.size());
    if (node.parent != LodNode::kNone) tree.nodes[node.parent].children.push_back(new_id[id]);
    tree.nodes.push_back(std::move(node));
    std::vector<std::uint32_t>().swap(own[id]);  // free as we go: big clouds hold 2 copies at most
  }
  tree.point_count = tree.indices.size();
  return tree;
}

}  // namespace cloudforge::viewer
