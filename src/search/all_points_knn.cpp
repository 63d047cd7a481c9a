#include "cloudforge/search/all_points_knn.hpp"

#include <algorithm>
#include <bit>
#include <limits>

#include "core/fresh_array.hpp"
#include "search/knn_kernel_dispatch.hpp"

namespace cloudforge {
namespace {

using detail::KnnBox;
using detail::kKnnLeafMin;
// Subtrees larger than this are built in parallel.
constexpr std::size_t kParallelBuild = 1 << 15;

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

}  // namespace

// A complete binary kd-tree in implicit layout (children of node i: 2i + 1, 2i + 2): every split
// is at the median by count, so all leaves lie at one depth and the layout needs no pointers.
struct AllPointsKnn::Impl {
  std::vector<float> xs, ys, zs;          // points leaf by leaf
  std::vector<std::uint32_t> ids;         // their positions in the input
  std::vector<KnnBox> boxes;                 // tight bounds of every node's points
  std::vector<std::uint32_t> leaf_begin;  // leaf l holds [leaf_begin[l], leaf_begin[l + 1])
  std::size_t first_leaf = 0;

  explicit Impl(std::span<const Eigen::Vector3f> points) {
    std::vector<Item> items;
    items.reserve(points.size());
    detail::advise_huge_pages(items.data(), items.capacity() * sizeof(Item));
    for (std::size_t i = 0; i < points.size(); ++i) {
      const auto& p = points[i];
      if (p.allFinite()) items.push_back({{p.x(), p.y(), p.z()}, static_cast<std::uint32_t>(i)});
    }
    const std::size_t n = items.size();
    if (n == 0) return;
    std::size_t leaves = 1;
    while (n / (2 * leaves) >= kKnnLeafMin) leaves *= 2;
    first_leaf = leaves - 1;
    boxes.resize(2 * leaves - 1);
    leaf_begin.resize(leaves + 1);
    leaf_begin[leaves] = static_cast<std::uint32_t>(n);
    build(items.data(), 0, 0, n);
    detail::allocate_array(xs, n);
    detail::allocate_array(ys, n);
    detail::allocate_array(zs, n);
    detail::allocate_array(ids, n);
    parallel_for(n, 1 << 14, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        xs[i] = items[i].p[0];
        ys[i] = items[i].p[1];
        zs[i] = items[i].p[2];
        ids[i] = items[i].id;
      }
    });
  }

  void build(Item* items, std::size_t node, std::size_t b, std::size_t e) {
    const KnnBox box = bounds(items + b, items + e);
    boxes[node] = box;
    if (node >= first_leaf) {
      leaf_begin[node - first_leaf] = static_cast<std::uint32_t>(b);
      return;
    }
    int dim = 0;
    for (int d = 1; d < 3; ++d) {
      if (box.hi[d] - box.lo[d] > box.hi[dim] - box.lo[dim]) dim = d;
    }
    const std::size_t mid = b + (e - b) / 2;
    // Ties by id make the split, and so every result, independent of the library's nth_element.
    std::nth_element(items + b, items + mid, items + e, [dim](const Item& x, const Item& y) {
      return x.p[dim] != y.p[dim] ? x.p[dim] < y.p[dim] : x.id < y.id;
    });
    if (e - b > kParallelBuild) {
      parallel_invoke([&] { build(items, 2 * node + 1, b, mid); },
                      [&] { build(items, 2 * node + 2, mid, e); });
    } else {
      build(items, 2 * node + 1, b, mid);
      build(items, 2 * node + 2, mid, e);
    }
  }

  detail::KnnTreeView view() const {
    return {xs.data(), ys.data(), zs.data(), ids.data(), boxes.data(), leaf_begin.data(),
            first_leaf};
  }

  std::size_t leaf_of(std::size_t j) const {
    return std::size_t(std::upper_bound(leaf_begin.begin(), leaf_begin.end(), j) -
                       leaf_begin.begin()) -
           1;
  }
};

AllPointsKnn::AllPointsKnn(std::span<const Eigen::Vector3f> points)
    : impl_(std::make_unique<Impl>(points)) {}

AllPointsKnn::~AllPointsKnn() = default;

std::size_t AllPointsKnn::size() const {
  return impl_->ids.size();
}

std::uint32_t AllPointsKnn::point_of(std::size_t j) const {
  return impl_->ids[j];
}

std::size_t AllPointsKnn::align(std::size_t j) const {
  if (j >= size()) return size();
  return impl_->leaf_begin[impl_->leaf_of(j)];
}

void AllPointsKnn::search(std::size_t begin, std::size_t end, std::size_t k, Neighbor* out) const {
  const std::size_t w = width(k);
  if (w == 0 || begin >= end) return;
  const Impl& t = *impl_;
  std::vector<std::uint64_t> keys(detail::kKnnLeafMax * w);
  detail::search_kernel(detail::knn_kernel_for(w))(t.view(), t.leaf_begin.size() - 1, t.leaf_of(begin),
                                           begin, end, w, keys.data(), out);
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
  detail::allocate_array(lists.items, lists.offsets.back());
  for_each_knn(knn, k, progress, "nearest neighbours",
               [&](std::size_t point, std::span<const Neighbor> found) {
                 std::copy(found.begin(), found.end(),
                           lists.items.begin() + std::ptrdiff_t(lists.offsets[point]));
               });
  return lists;
}

}  // namespace cloudforge
