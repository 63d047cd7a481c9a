// LOD tree over the search module's octree: inner nodes keep one point per grid cell of those
// their ancestors left, leaves keep the rest. Built level by level: the nodes of a level own
// disjoint ranges of the octree's point order, so they run in parallel and the result does not
// depend on the thread count.
#include "cloudforge/viewer/lod_octree.hpp"

#include <algorithm>
#include <cmath>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/search/octree.hpp"

namespace cloudforge::viewer {
namespace {

constexpr std::uint32_t kTaken = 0xffffffffu;         // cell id of a point an ancestor took
constexpr std::size_t kGrain = std::size_t{1} << 15;  // points per parallel chunk
// Inner nodes with more points than this compute their cells in parallel (the root's pass over
// every point would otherwise run on one thread).
constexpr std::size_t kSplitNodeAbove = std::size_t{1} << 18;

// Grid cells already holding a point of the current node, one bit each.
class CellBitmap {
 public:
  explicit CellBitmap(std::uint32_t resolution)
      : words_((std::size_t{resolution} * resolution * resolution + 63) / 64, 0) {}
  // Marks the cell; returns true when it was empty.
  bool claim(std::uint32_t cell) {
    const std::uint64_t bit = std::uint64_t{1} << (cell % 64);
    std::uint64_t& word = words_[cell / 64];
    const bool empty = (word & bit) == 0;
    word |= bit;
    return empty;
  }

 private:
  std::vector<std::uint64_t> words_;
};

// The grid cell of a point inside one node (cells clamp at the node's faces).
struct NodeGrid {
  Eigen::Vector3d origin;
  double inverse_cell = 0;
  std::uint32_t resolution = 0;

  std::uint32_t axis(float coordinate, int a) const {
    const double t = (static_cast<double>(coordinate) - origin[a]) * inverse_cell;
    if (!(t > 0)) return 0;
    return t >= resolution ? resolution - 1 : static_cast<std::uint32_t>(t);  // trunc == floor
  }
  std::uint32_t cell(const Eigen::Vector3f& p) const {
    return (axis(p.z(), 2) * resolution + axis(p.y(), 1)) * resolution + axis(p.x(), 0);
  }
};

struct Builder {
  std::span<const Eigen::Vector3f> sorted;      // the points in octree order
  std::vector<std::uint8_t> taken;              // per octree position: an ancestor kept it
  std::vector<std::vector<std::uint32_t>> own;  // per octree node: the positions it keeps
  std::uint32_t resolution = 0;
  std::vector<std::uint32_t> cell;  // per position: big nodes' cells (their ranges are disjoint)

  void keep(std::uint32_t node, std::uint32_t k) {
    taken[k] = 1;
    own[node].push_back(k);
  }

  void leaf(std::uint32_t id, const OctreeNode& on) {
    for (std::uint32_t k = on.begin; k < on.end; ++k) {
      if (!taken[k]) keep(id, k);
    }
  }

  void inner(std::uint32_t id, const OctreeNode& on) {
    const NodeGrid grid{on.min, resolution / on.size, resolution};
    CellBitmap cells(resolution);
    if (on.point_count() <= kSplitNodeAbove) {
      for (std::uint32_t k = on.begin; k < on.end; ++k) {
        if (!taken[k] && cells.claim(grid.cell(sorted[k]))) keep(id, k);
      }
      return;
    }
    // Cells in parallel, then the first point of each cell (in order) claims it.
    parallel_for(on.point_count(), kGrain, [&](std::size_t b, std::size_t e) {
      for (std::size_t k = on.begin + b; k < on.begin + e; ++k) {
        cell[k] = taken[k] ? kTaken : grid.cell(sorted[k]);
      }
    });
    for (std::uint32_t k = on.begin; k < on.end; ++k) {
      if (cell[k] != kTaken && cells.claim(cell[k])) keep(id, k);
    }
  }
};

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
  const std::size_t m = order.size();

  // Pass 1, level by level (the octree stores nodes so): each node takes its points from those
  // of its range no ancestor took. Reads the points in octree order, front to back.
  std::vector<Eigen::Vector3f> sorted(m);
  parallel_for(m, kGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) sorted[k] = points[order[k]];
  });
  Builder builder{sorted, std::vector<std::uint8_t>(m, 0),
                  std::vector<std::vector<std::uint32_t>>(onodes.size()), options.grid_resolution};
  if (m > kSplitNodeAbove) builder.cell.resize(m);  // one buffer for every big node of every level
  for (std::size_t level = 0; level < onodes.size();) {
    std::size_t next = level;
    while (next < onodes.size() && onodes[next].depth == onodes[level].depth) ++next;
    parallel_for(next - level, 1, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = level + b; i < level + e; ++i) {
        const auto id = static_cast<std::uint32_t>(i);
        if (onodes[i].is_leaf()) {
          builder.leaf(id, onodes[i]);
        } else {
          builder.inner(id, onodes[i]);
        }
      }
    });
    level = next;
  }
  std::vector<Eigen::Vector3f>().swap(sorted);
  std::vector<std::vector<std::uint32_t>>& own = builder.own;

  // Pass 2, children before parents: drop subtrees whose points all went to ancestors.
  std::vector<std::size_t> subtree(onodes.size(), 0);
  for (std::size_t id = onodes.size(); id-- > 0;) {
    subtree[id] += own[id].size();
    if (onodes[id].parent != OctreeNode::kNone) subtree[onodes[id].parent] += subtree[id];
  }

  // Pass 3: the kept nodes, renumbered in the same level order; their indices copied in parallel.
  LodTree tree;
  std::vector<std::uint32_t> new_id(onodes.size(), LodNode::kNone);
  std::vector<std::uint32_t> kept;
  std::uint32_t offset = 0;
  for (std::size_t id = 0; id < onodes.size(); ++id) {
    if (subtree[id] == 0) continue;
    const OctreeNode& on = onodes[id];
    LodNode node;
    node.min = on.min;
    node.size = on.size;
    node.spacing = on.size / options.grid_resolution;
    node.depth = on.depth;
    node.parent = on.parent == OctreeNode::kNone ? LodNode::kNone : new_id[on.parent];
    node.begin = offset;
    offset += static_cast<std::uint32_t>(own[id].size());
    node.end = offset;
    new_id[id] = static_cast<std::uint32_t>(tree.nodes.size());
    if (node.parent != LodNode::kNone) tree.nodes[node.parent].children.push_back(new_id[id]);
    tree.nodes.push_back(std::move(node));
    kept.push_back(static_cast<std::uint32_t>(id));
  }
  tree.indices.resize(offset);
  parallel_for(kept.size(), 1, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      std::uint32_t* out = tree.indices.data() + tree.nodes[i].begin;
      for (const std::uint32_t k : own[kept[i]]) *out++ = order[k];
      std::vector<std::uint32_t>().swap(own[kept[i]]);  // free as we go
    }
  });
  tree.point_count = tree.indices.size();
  return tree;
}

}  // namespace cloudforge::viewer
