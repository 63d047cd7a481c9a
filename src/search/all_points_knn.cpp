#include "cloudforge/search/all_points_knn.hpp"

#include <algorithm>
#include <string>
#include <utility>

#include "cloudforge/core/error.hpp"
#include "core/fresh_array.hpp"
#include "search/bulk_allocator.hpp"
#include "search/knn_kernel_dispatch.hpp"

namespace cloudforge {
namespace {

using search::detail::kKnnLeafMax;
using search::detail::KnnBox;
// Below this depth splits are at the middle of the box; deeper, by count, which bounds the depth
// (and the search's stack) whatever the points: search::detail::kKnnMaxDepth.
constexpr std::size_t kMidpointDepth = search::detail::kKnnMidpointDepth;
// align() cuts a leaf of copies of one point every kRun points (a leaf of distinct points holds
// fewer), so that every batch of for_each_knn makes progress.
constexpr std::size_t kRun = 256;

struct Item {
  float p[3];
  std::uint32_t id;
};

KnnBox bounds(const Item* b, const Item* e) {
  KnnBox box{{b->p[0], b->p[1], b->p[2]}, {b->p[0], b->p[1], b->p[2]}};
  for (const Item* it = b + 1; it < e; ++it) {
    for (int d = 0; d < 3; ++d) {
      box.lo[d] = std::min(box.lo[d], it->p[d]);
      box.hi[d] = std::max(box.hi[d], it->p[d]);
    }
  }
  return box;
}

bool same_position(const Item& x, const Item& y) {
  return x.p[0] == y.p[0] && x.p[1] == y.p[1] && x.p[2] == y.p[2];
}

// Where items [b, e) (more than a leaf holds, not all at one position) split: at the middle of
// the box's longest side, slid to the nearest point when one side would be empty, so that a
// stray point far from the rest ends alone in a small leaf instead of widening a leaf of surface
// points (a count-median split would). Deep nodes split by count (ties by the other coordinates,
// then id), at the edge of the median's run of equal points, so that copies of a point stay in
// one leaf; deeper still, by plain count, which bounds the depth: search::detail::kKnnMaxDepth.
std::size_t split(Item* items, std::size_t b, std::size_t e, const KnnBox& box, std::size_t depth) {
  int dim = 0;
  for (int d = 1; d < 3; ++d) {
    if (box.hi[d] - box.lo[d] > box.hi[dim] - box.lo[dim]) dim = d;
  }
  const float lo = box.lo[dim], hi = box.hi[dim];
  if (depth < kMidpointDepth && lo < hi) {
    // Halves first: hi - lo may overflow. The box is tight, so a point lies at lo (< cut, going
    // left) and one at hi (>= cut, going right; rounding keeps the sum of halves <= hi): both
    // sides get points.
    float cut = lo * 0.5f + hi * 0.5f;
    if (!(cut > lo)) cut = hi;  // lo and hi adjacent floats: the points at hi go right
    const std::size_t mid =
        std::size_t(std::partition(items + b, items + e,
                                   [dim, cut](const Item& it) { return it.p[dim] < cut; }) -
                    items);
    return mid;
  }
  const std::size_t mid = b + (e - b) / 2;
  const int d1 = (dim + 1) % 3, d2 = (dim + 2) % 3;
  // A total order (ties by id) makes the split, and so the search order, independent of the
  // library's nth_element.
  std::nth_element(items + b, items + mid, items + e, [=](const Item& x, const Item& y) {
    if (x.p[dim] != y.p[dim]) return x.p[dim] < y.p[dim];
    if (x.p[d1] != y.p[d1]) return x.p[d1] < y.p[d1];
    if (x.p[d2] != y.p[d2]) return x.p[d2] < y.p[d2];
    return x.id < y.id;
  });
  if (depth >= kMidpointDepth + search::detail::kKnnGroupDepth) return mid;
  // The median's copies: the end of [b, mid) and the start of [mid, e). Not every point is one
  // of them (the box is not one point), so one edge of the run leaves both sides non-empty.
  const Item pivot = items[mid];
  const auto is_copy = [&pivot](const Item& it) { return same_position(it, pivot); };
  const std::size_t run_begin = std::size_t(
      std::partition(items + b, items + mid, [&](const Item& it) { return !is_copy(it); }) - items);
  const std::size_t run_end = std::size_t(std::partition(items + mid, items + e, is_copy) - items);
  if (run_begin == b) return run_end;
  if (run_end == e) return run_begin;
  return mid - run_begin <= run_end - mid ? run_begin : run_end;
}

bool one_position(const KnnBox& box) {
  return box.lo[0] == box.hi[0] && box.lo[1] == box.hi[1] && box.lo[2] == box.hi[2];
}

}  // namespace

// A binary kd-tree in one array of nodes, children in adjacent pairs (left odd, right even),
// built level by level so that the layout is the same for any thread count. Leaves hold at most
// kKnnLeafMax points, or copies of one point; each distinct position is stored once, leaf by
// leaf in depth-first order (a spatially coherent order), with the ids of its copies.
struct AllPointsKnn::Impl {
  template <typename T>
  using Array = search::detail::BulkVector<T, std::size_t{512} << 10>;
  Array<float> xs, ys, zs;                // distinct positions leaf by leaf
  Array<std::uint32_t> ids;               // the smallest id at each position
  Array<std::uint32_t> copy_begin;        // position u's ids: point_ids[copy_begin[u], [u + 1])
  Array<std::uint32_t> point_ids;         // every id (the search order): by position, ascending
  std::vector<KnnBox> boxes;              // tight bounds of every node's points
  std::vector<std::uint32_t> child;       // a node's left child (right = left + 1); 0: a leaf
  std::vector<std::uint32_t> parent;      // a node's parent (the root's: 0)
  std::vector<std::uint32_t> node_leaf;   // a leaf node's leaf number
  std::vector<std::uint32_t> leaf_node;   // leaf l's node
  std::vector<std::uint32_t> leaf_begin;  // leaf l holds positions [leaf_begin[l], [l + 1])
  std::vector<std::uint32_t> leaf_point;  // and points [leaf_point[l], leaf_point[l + 1])

  explicit Impl(std::span<const Eigen::Vector3f> points) {
    // Ids are 32-bit and 0xFFFFFFFF marks an empty slot; nodes number at most 2 per point.
    if (points.size() >= std::size_t{0x7FFFFFFF}) {
      throw InvalidArgument("points", "more than 2^31 - 2 points (" +
                                          std::to_string(points.size()) + ") for one kNN index");
    }
    Array<Item> items;
    items.reserve(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      const auto& p = points[i];
      if (p.allFinite()) items.push_back({{p.x(), p.y(), p.z()}, static_cast<std::uint32_t>(i)});
    }
    const std::size_t n = items.size();
    if (n == 0) return;
    build(items);
    store_positions(items);
  }

  // Sorts each leaf's points (by coordinates, then id) so that copies of a point are adjacent,
  // ids ascending, and stores each run once.
  void store_positions(Array<Item>& items) {
    const std::size_t leaves = leaf_point.size() - 1;
    std::vector<std::uint32_t> runs(leaves + 1, 0);
    parallel_for(leaves, 64, [&](std::size_t lb, std::size_t le) {
      for (std::size_t l = lb; l < le; ++l) {
        Item* b = items.data() + leaf_point[l];
        Item* e = items.data() + leaf_point[l + 1];
        std::sort(b, e, [](const Item& x, const Item& y) {
          for (int d = 0; d < 3; ++d) {
            if (x.p[d] != y.p[d]) return x.p[d] < y.p[d];
          }
          return x.id < y.id;
        });
        std::uint32_t count = 1;
        for (const Item* it = b + 1; it < e; ++it) count += same_position(it[-1], *it) ? 0 : 1;
        runs[l + 1] = count;
      }
    });
    for (std::size_t l = 0; l < leaves; ++l) runs[l + 1] += runs[l];
    const std::size_t m = runs.back();
    leaf_begin.assign(runs.begin(), runs.end());
    xs.resize(m);
    ys.resize(m);
    zs.resize(m);
    ids.resize(m);
    copy_begin.resize(m + 1);
    point_ids.resize(items.size());
    copy_begin[m] = static_cast<std::uint32_t>(items.size());
    parallel_for(leaves, 64, [&](std::size_t lb, std::size_t le) {
      for (std::size_t l = lb; l < le; ++l) {
        std::size_t u = leaf_begin[l];
        for (std::size_t j = leaf_point[l]; j < leaf_point[l + 1]; ++j) {
          point_ids[j] = items[j].id;
          if (j > leaf_point[l] && same_position(items[j - 1], items[j])) continue;
          xs[u] = items[j].p[0];
          ys[u] = items[j].p[1];
          zs[u] = items[j].p[2];
          ids[u] = items[j].id;
          copy_begin[u++] = static_cast<std::uint32_t>(j);
        }
      }
    });
  }

  // One level at a time: the level's nodes are bounded and split in parallel, then their
  // children are numbered in order.
  void build(Array<Item>& items) {
    struct Range {
      std::uint32_t node, b, e, mid;
    };
    std::vector<Range> level{{0, 0, static_cast<std::uint32_t>(items.size()), 0}}, next;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> leaves;  // (first point, node)
    // Typical leaves hold more than 8 points; growing past the estimate only costs a copy.
    const std::size_t nodes_estimate = 2 * (items.size() / 8) + 1;
    boxes.reserve(nodes_estimate);
    child.reserve(nodes_estimate);
    parent.reserve(nodes_estimate);
    leaves.reserve(nodes_estimate / 2 + 1);
    boxes.resize(1);
    child.assign(1, 0);
    parent.assign(1, 0);
    for (std::size_t depth = 0; !level.empty(); ++depth) {
      parallel_for(level.size(), 1, [&](std::size_t lb, std::size_t le) {
        for (std::size_t i = lb; i < le; ++i) {
          Range& r = level[i];
          const KnnBox box = bounds(items.data() + r.b, items.data() + r.e);
          boxes[r.node] = box;
          // A leaf: few points, or copies of one point (searched once however many).
          r.mid = r.e - r.b <= kKnnLeafMax || one_position(box)
                      ? r.b
                      : static_cast<std::uint32_t>(split(items.data(), r.b, r.e, box, depth));
        }
      });
      next.clear();
      for (const Range& r : level) {
        if (r.mid == r.b) {
          leaves.emplace_back(r.b, r.node);
          continue;
        }
        const auto left = static_cast<std::uint32_t>(boxes.size());
        child[r.node] = left;
        boxes.resize(left + 2);
        child.resize(left + 2, 0);
        parent.resize(left + 2, r.node);
        next.push_back({left, r.b, r.mid, 0});
        next.push_back({left + 1, r.mid, r.e, 0});
      }
      std::swap(level, next);
    }
    std::sort(leaves.begin(), leaves.end());
    node_leaf.assign(boxes.size(), 0);
    leaf_node.resize(leaves.size());
    leaf_point.resize(leaves.size() + 1);
    for (std::size_t l = 0; l < leaves.size(); ++l) {
      leaf_point[l] = leaves[l].first;
      leaf_node[l] = leaves[l].second;
      node_leaf[leaves[l].second] = static_cast<std::uint32_t>(l);
    }
    leaf_point.back() = static_cast<std::uint32_t>(items.size());
  }

  search::detail::KnnTreeView view() const {
    return {xs.data(),
            ys.data(),
            zs.data(),
            ids.data(),
            copy_begin.data(),
            point_ids.data(),
            boxes.data(),
            child.data(),
            parent.data(),
            node_leaf.data(),
            leaf_node.data(),
            leaf_begin.data(),
            leaf_begin.size() - 1};
  }

  // The leaf holding point j of the search order.
  std::size_t leaf_of(std::size_t j) const {
    return std::size_t(std::upper_bound(leaf_point.begin(), leaf_point.end(), j) -
                       leaf_point.begin()) -
           1;
  }
};

AllPointsKnn::AllPointsKnn(std::span<const Eigen::Vector3f> points)
    : impl_(std::make_unique<Impl>(points)) {}

AllPointsKnn::~AllPointsKnn() = default;

std::size_t AllPointsKnn::size() const {
  return impl_->point_ids.size();
}

std::uint32_t AllPointsKnn::point_of(std::size_t j) const {
  return impl_->point_ids[j];
}

std::size_t AllPointsKnn::align(std::size_t j) const {
  if (j >= size()) return size();
  // A leaf of many copies is searched once per run of kRun points: batches still split it.
  const std::size_t start = impl_->leaf_point[impl_->leaf_of(j)];
  return start + (j - start) / kRun * kRun;
}

void AllPointsKnn::search(std::size_t begin, std::size_t end, std::size_t k, Neighbor* out) const {
  const std::size_t w = width(k);
  if (w == 0 || begin >= end) return;
  const Impl& t = *impl_;
  std::vector<std::uint64_t> keys(search::detail::kKnnLeafMax * w);
  const search::detail::KnnTreeView tree = t.view();
  search::detail::search_kernel(search::detail::knn_kernel_for(w))(
      {&tree, t.leaf_of(begin), begin, end, w, keys.data(), out});
}

NeighborLists knn_all(std::span<const Eigen::Vector3f> points, std::size_t k,
                      const Progress& progress) {
  const AllPointsKnn knn(points);
  const std::size_t w = knn.width(k);
  NeighborLists lists;
  lists.offsets.resize(points.size() + 1);
  for (std::size_t i = 0; i < points.size(); ++i) {
    lists.offsets[i + 1] = lists.offsets[i] + (points[i].allFinite() ? w : 0);
  }
  core::detail::allocate_array(lists.items, lists.offsets.back());
  for_each_knn(knn, k, progress, "nearest neighbours",
               [&](std::size_t point, std::span<const Neighbor> found) {
                 std::copy(found.begin(), found.end(),
                           lists.items.begin() + std::ptrdiff_t(lists.offsets[point]));
               });
  return lists;
}

}  // namespace cloudforge
