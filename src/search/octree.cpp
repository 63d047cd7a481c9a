#include "cloudforge/search/octree.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <string>

#include "bulk_allocator.hpp"
#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/search/morton.hpp"
#include "finite_bounds.hpp"
#include "radix_sort.hpp"

namespace cloudforge {
namespace {

constexpr std::size_t kMaxDepth = 21;  // 3 * 21 = 63 bits of Morton code

void validate(const OctreeOptions& o) {
  if (o.max_depth > kMaxDepth) {
    throw InvalidArgument("max_depth", "must be at most 21, got " + std::to_string(o.max_depth));
  }
  if (!(o.min_cell_size >= 0) || !std::isfinite(o.min_cell_size)) {
    throw InvalidArgument("min_cell_size", "must be a finite length >= 0 (metres)");
  }
}

}  // namespace

Octree::Octree(std::span<const Eigen::Vector3f> points, const OctreeOptions& options)
    : points_(points) {
  validate(options);
  const std::size_t limit = options.max_points_per_leaf;
  build(options, [limit](const OctreeNode& n, std::span<const std::uint32_t>) {
    return n.point_count() > limit;
  });
}

Octree::Octree(std::span<const Eigen::Vector3f> points, const OctreeOptions& options,
               const SplitTest& should_split)
    : points_(points) {
  validate(options);
  build(options, should_split);
}

void Octree::build(const OctreeOptions& options, const SplitTest& should_split) {
  const std::size_t n = points_.size();
  if (n >= std::numeric_limits<std::uint32_t>::max()) {
    throw InvalidArgument("points", "more than 2^32-2 points (" + std::to_string(n) + ")");
  }
  const search::detail::FiniteBounds bounds = search::detail::finite_bounds(points_);
  if (bounds.count == 0) return;
  const std::size_t m = bounds.count;
  const Eigen::Vector3d lo = bounds.min.cast<double>();
  const double size = (bounds.max.cast<double>() - lo).maxCoeff();
  const unsigned levels = static_cast<unsigned>(options.max_depth);
  const double cells = std::ldexp(1.0, static_cast<int>(levels));
  const double scale = size > 0 ? cells / size : 0;
  const std::uint64_t top = (std::uint64_t{1} << levels) - 1;
  // Morton code of a point on the 2^levels grid over the cube (bit 0 of each triple: x).
  auto code_of = [&](const Eigen::Vector3f& p) {
    std::uint64_t code = 0;
    for (int a = 0; a < 3; ++a) {
      const double t = std::floor((static_cast<double>(p[a]) - lo[a]) * scale);
      const std::uint64_t c = t <= 0 ? 0 : std::min(top, static_cast<std::uint64_t>(t));
      code |= morton_spread(c) << a;
    }
    return code;
  };

  // Sort the finite points by Morton code (sentinel after every code for non-finite points).
  const unsigned code_bits = 3 * levels + 1;
  const std::uint64_t sentinel = std::uint64_t{1} << (3 * levels);
  const unsigned index_bits = static_cast<unsigned>(std::bit_width(n - 1));
  search::detail::BulkVector<std::uint64_t> codes(m);
  indices_.resize(m);
  constexpr std::size_t kGrain = std::size_t{1} << 14;
  if (code_bits + index_bits <= 64) {
    search::detail::BulkVector<std::uint64_t> words(n), scratch;
    parallel_for(n, kGrain, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        const std::uint64_t c = points_[i].allFinite() ? code_of(points_[i]) : sentinel;
        words[i] = (c << index_bits) | i;
      }
    });
    search::detail::radix_sort(words, scratch, code_bits,
                               [index_bits](std::uint64_t w) { return w >> index_bits; });
    const std::uint64_t mask = (std::uint64_t{1} << index_bits) - 1;
    parallel_for(m, kGrain, [&](std::size_t b, std::size_t e) {
      for (std::size_t j = b; j < e; ++j) {
        codes[j] = words[j] >> index_bits;
        indices_[j] = static_cast<std::uint32_t>(words[j] & mask);
      }
    });
  } else {
    struct Item {
      std::uint64_t code;
      std::uint32_t index;
    };
    search::detail::BulkVector<Item> items(n), scratch;
    parallel_for(n, kGrain, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        items[i] = {points_[i].allFinite() ? code_of(points_[i]) : sentinel,
                    static_cast<std::uint32_t>(i)};
      }
    });
    search::detail::radix_sort(items, scratch, code_bits, [](const Item& it) { return it.code; });
    parallel_for(m, kGrain, [&](std::size_t b, std::size_t e) {
      for (std::size_t j = b; j < e; ++j) {
        codes[j] = items[j].code;
        indices_[j] = items[j].index;
      }
    });
  }

  // Top-down, level by level: split decisions of a level in parallel, children appended in order.
  OctreeNode root;
  root.min = lo;
  root.size = size;
  root.end = static_cast<std::uint32_t>(m);
  nodes_.push_back(root);
  std::size_t level_begin = 0, level_end = 1;
  std::vector<char> split;
  for (unsigned d = 0; level_begin < level_end; ++d) {
    depth_ = d;
    const std::size_t count = level_end - level_begin;
    split.assign(count, 0);
    if (d < levels) {
      parallel_for(count, 1, [&](std::size_t b, std::size_t e) {
        for (std::size_t k = b; k < e; ++k) {
          const OctreeNode& node = nodes_[level_begin + k];
          if (node.point_count() < 2 || !(node.size > options.min_cell_size)) continue;
          split[k] = should_split(node, points_of(node)) ? 1 : 0;
        }
      });
    }
    const unsigned shift = 3 * (levels - 1 - std::min(d, levels - 1));
    for (std::size_t k = 0; k < count; ++k) {
      if (!split[k]) continue;
      const std::uint32_t id = static_cast<std::uint32_t>(level_begin + k);
      const OctreeNode parent = nodes_[id];
      const double half = parent.size / 2;
      std::uint32_t first = parent.begin;
      for (std::uint32_t octant = 0; octant < 8; ++octant) {
        const auto stop =
            std::partition_point(codes.begin() + first, codes.begin() + parent.end,
                                 [&](std::uint64_t c) { return ((c >> shift) & 7) <= octant; });
        const auto last = static_cast<std::uint32_t>(stop - codes.begin());
        if (last == first) continue;
        OctreeNode child;
        child.min = parent.min + Eigen::Vector3d((octant & 1) ? half : 0, (octant & 2) ? half : 0,
                                                 (octant & 4) ? half : 0);
        child.size = half;
        child.depth = d + 1;
        child.parent = id;
        child.begin = first;
        child.end = last;
        nodes_[id].children[octant] = static_cast<std::uint32_t>(nodes_.size());
        nodes_[id].leaf = false;
        nodes_.push_back(child);
        first = last;
      }
    }
    level_begin = level_end;
    level_end = nodes_.size();
  }
}

std::vector<std::uint32_t> Octree::leaves() const {
  std::vector<std::uint32_t> out;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    if (nodes_[i].leaf) out.push_back(static_cast<std::uint32_t>(i));
  }
  std::sort(out.begin(), out.end(),
            [&](std::uint32_t a, std::uint32_t b) { return nodes_[a].begin < nodes_[b].begin; });
  return out;
}

std::vector<std::uint32_t> Octree::nodes_at_depth(std::size_t depth) const {
  std::vector<std::uint32_t> out;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    if (nodes_[i].depth == depth) out.push_back(static_cast<std::uint32_t>(i));
  }
  return out;
}

std::vector<std::uint32_t> Octree::cut_at_depth(std::size_t depth) const {
  std::vector<std::uint32_t> out;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const OctreeNode& n = nodes_[i];
    if (n.depth == depth || (n.leaf && n.depth < depth))
      out.push_back(static_cast<std::uint32_t>(i));
  }
  std::sort(out.begin(), out.end(),
            [&](std::uint32_t a, std::uint32_t b) { return nodes_[a].begin < nodes_[b].begin; });
  return out;
}

void Octree::radius_search(const Eigen::Vector3f& query, float radius,
                           std::vector<Neighbor>& out) const {
  if (!(radius > 0) || !std::isfinite(radius)) {
    throw InvalidArgument("radius", "must be a finite distance > 0 (metres)");
  }
  out.clear();
  if (nodes_.empty() || !query.allFinite()) return;
  const float r2 = radius * radius;
  const Eigen::Vector3d q = query.cast<double>();
  // Generous pruning: boxes grow by a hair (quantization rounding) and the radius by float
  // rounding of the final test, which alone decides membership.
  const double slack = nodes_[0].size * 1e-7 + 1e-30;
  const double reach = static_cast<double>(radius) * (1 + 1e-5) + slack;
  const double reach2 = reach * reach;
  std::vector<std::uint32_t> stack{0};
  while (!stack.empty()) {
    const OctreeNode& node = nodes_[stack.back()];
    stack.pop_back();
    double d2 = 0;
    for (int a = 0; a < 3; ++a) {
      const double lo = node.min[a], hi = node.min[a] + node.size;
      const double gap = q[a] < lo ? lo - q[a] : (q[a] > hi ? q[a] - hi : 0.0);
      d2 += gap * gap;
    }
    if (d2 > reach2) continue;
    if (node.leaf) {
      for (const std::uint32_t i : points_of(node)) {
        const float d = squared_distance(points_[i], query);
        if (d <= r2) out.push_back({i, d});
      }
      continue;
    }
    for (const std::uint32_t c : node.children) {
      if (c != OctreeNode::kNone) stack.push_back(c);
    }
  }
  std::sort(out.begin(), out.end(), [](const Neighbor& a, const Neighbor& b) {
    return a.squared_distance != b.squared_distance ? a.squared_distance < b.squared_distance
                                                    : a.index < b.index;
  });
}

}  // namespace cloudforge
