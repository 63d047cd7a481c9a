#include "cloudforge/search/all_points_knn.hpp"

#include <algorithm>
#include <bit>
#include <limits>

#include "core/fresh_array.hpp"

namespace cloudforge {
namespace {

// Leaves hold between kLeafMin and 2 * kLeafMin points: small enough to prune well, large
// enough that a leaf's distances vectorise.
constexpr std::size_t kLeafMin = 16;
constexpr std::size_t kLeafMax = 2 * kLeafMin;
// Subtrees larger than this are built in parallel.
constexpr std::size_t kParallelBuild = 1 << 15;

struct Item {
  float p[3];
  std::uint32_t id;
};

struct Box {
  float lo[3], hi[3];
};

Box bounds(const Item* b, const Item* e) {
  Box box{{b->p[0], b->p[1], b->p[2]}, {b->p[0], b->p[1], b->p[2]}};
  for (const Item* it = b + 1; it < e; ++it) {
    for (int d = 0; d < 3; ++d) {
      box.lo[d] = std::min(box.lo[d], it->p[d]);
      box.hi[d] = std::max(box.hi[d], it->p[d]);
    }
  }
  return box;
}

// A lower bound of squared_distance(p, q) for every p in the box, computed with the same float
// operations in the same order: float rounding is monotone, so the bound holds to the last bit
// and pruning a box whose bound exceeds the k-th distance never loses a point, ties included.
float box_distance(const Box& b, float qx, float qy, float qz) {
  const float dx = qx < b.lo[0] ? b.lo[0] - qx : (qx > b.hi[0] ? qx - b.hi[0] : 0.0f);
  const float dy = qy < b.lo[1] ? b.lo[1] - qy : (qy > b.hi[1] ? qy - b.hi[1] : 0.0f);
  const float dz = qz < b.lo[2] ? b.lo[2] - qz : (qz > b.hi[2] ? qz - b.hi[2] : 0.0f);
  return dx * dx + dy * dy + dz * dz;
}

// A lower bound of box_distance(b, q) for every q in the box a, by the same monotonicity.
float box_gap(const Box& a, const Box& b) {
  const float dx =
      b.lo[0] > a.hi[0] ? b.lo[0] - a.hi[0] : (a.lo[0] > b.hi[0] ? a.lo[0] - b.hi[0] : 0.0f);
  const float dy =
      b.lo[1] > a.hi[1] ? b.lo[1] - a.hi[1] : (a.lo[1] > b.hi[1] ? a.lo[1] - b.hi[1] : 0.0f);
  const float dz =
      b.lo[2] > a.hi[2] ? b.lo[2] - a.hi[2] : (a.lo[2] > b.hi[2] ? a.lo[2] - b.hi[2] : 0.0f);
  return dx * dx + dy * dy + dz * dz;
}

// Sort key ordering candidates by (squared distance, index) in one integer comparison: the bits
// of a non-negative float order like the float.
std::uint64_t key_of(float squared_distance, std::uint32_t index) {
  return std::uint64_t{std::bit_cast<std::uint32_t>(squared_distance)} << 32 | index;
}

constexpr std::uint64_t kEmpty = std::numeric_limits<std::uint64_t>::max();

}  // namespace

// A complete binary kd-tree in implicit layout (children of node i: 2i + 1, 2i + 2): every split
// is at the median by count, so all leaves lie at one depth and the layout needs no pointers.
struct AllPointsKnn::Impl {
  std::vector<float> xs, ys, zs;          // points leaf by leaf
  std::vector<std::uint32_t> ids;         // their positions in the input
  std::vector<Box> boxes;                 // tight bounds of every node's points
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
    while (n / (2 * leaves) >= kLeafMin) leaves *= 2;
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
    const Box box = bounds(items + b, items + e);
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

  // The searches of every point of one leaf at once. They share one walk of the tree (a node
  // is entered while it may hold a neighbour of any of them, by box-to-box distance), and each
  // leaf met is a small dense block of distances; every query keeps its own sorted k best and
  // exact k-th distance, so results are those of separate searches.
  struct LeafBatch {
    std::size_t width = 0;
    std::size_t count = 0;  // the queries: points [first, first + count) of the leaf
    std::size_t first = 0;
    Box box{};
    std::uint64_t* keys = nullptr;  // count rows of width keys, sorted, kEmpty until filled
    float worst[kLeafMax];          // each query's k-th distance so far (inf until it has k)
    float any_worst = 0;            // the largest of them: bounds the shared walk

    void offer(std::size_t q, float squared_distance, std::uint32_t index) {
      std::uint64_t* row = keys + q * width;
      const std::uint64_t key = key_of(squared_distance, index);
      if (key >= row[width - 1]) return;
      std::size_t i = width - 1;
      for (; i > 0 && row[i - 1] > key; --i) row[i] = row[i - 1];
      row[i] = key;
      if (row[width - 1] != kEmpty) {
        worst[q] = std::bit_cast<float>(std::uint32_t(row[width - 1] >> 32));
      }
    }
  };

  void scan_leaf(std::size_t leaf, LeafBatch& batch) const {
    const std::size_t b = leaf_begin[leaf], e = leaf_begin[leaf + 1];
    const Box& box = boxes[first_leaf + leaf];
    for (std::size_t q = 0; q < batch.count; ++q) {
      const std::size_t j = batch.first + q;
      const float qx = xs[j], qy = ys[j], qz = zs[j];
      if (box_distance(box, qx, qy, qz) > batch.worst[q]) continue;
      float d[kLeafMax];
      // Same operations as squared_distance(point, query): bit-identical to KdTree's results.
      for (std::size_t i = b; i < e; ++i) {
        const float dx = xs[i] - qx, dy = ys[i] - qy, dz = zs[i] - qz;
        d[i - b] = dx * dx + dy * dy + dz * dz;
      }
      for (std::size_t i = b; i < e; ++i) {
        if (d[i - b] <= batch.worst[q]) batch.offer(q, d[i - b], ids[i]);
      }
    }
    batch.any_worst = *std::max_element(batch.worst, batch.worst + batch.count);
  }

  void descend(std::size_t node, LeafBatch& batch) const {
    if (node >= first_leaf) {
      scan_leaf(node - first_leaf, batch);
      return;
    }
    const std::size_t l = 2 * node + 1, r = l + 1;
    const float dl = box_gap(batch.box, boxes[l]), dr = box_gap(batch.box, boxes[r]);
    const std::size_t near = dl <= dr ? l : r, far = dl <= dr ? r : l;
    const float dfar = dl <= dr ? dr : dl;
    if (std::min(dl, dr) <= batch.any_worst) descend(near, batch);
    if (dfar <= batch.any_worst) descend(far, batch);
  }

  // The leaf's own points first (a tight bound at once), then the siblings on the way up.
  void search_leaf(std::size_t leaf, LeafBatch& batch) const {
    batch.first = leaf_begin[leaf];
    batch.count = leaf_begin[leaf + 1] - batch.first;
    batch.box = boxes[first_leaf + leaf];
    std::fill(batch.keys, batch.keys + batch.count * batch.width, kEmpty);
    std::fill(batch.worst, batch.worst + batch.count, std::numeric_limits<float>::infinity());
    scan_leaf(leaf, batch);
    for (std::size_t node = first_leaf + leaf; node > 0; node = (node - 1) / 2) {
      const std::size_t sibling = node % 2 == 1 ? node + 1 : node - 1;
      if (box_gap(batch.box, boxes[sibling]) <= batch.any_worst) descend(sibling, batch);
    }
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
  std::vector<std::uint64_t> keys(kLeafMax * w);
  Impl::LeafBatch batch;
  batch.width = w;
  batch.keys = keys.data();
  for (std::size_t leaf = t.leaf_of(begin);
       leaf + 1 < t.leaf_begin.size() && t.leaf_begin[leaf] < end; ++leaf) {
    t.search_leaf(leaf, batch);
    const std::size_t from = std::max(begin, batch.first);
    const std::size_t to = std::min(end, batch.first + batch.count);
    for (std::size_t j = from; j < to; ++j) {
      const std::uint64_t* row = keys.data() + (j - batch.first) * w;
      Neighbor* dst = out + (j - begin) * w;
      for (std::size_t i = 0; i < w; ++i) {
        dst[i] = {static_cast<std::uint32_t>(row[i]),
                  std::bit_cast<float>(std::uint32_t(row[i] >> 32))};
      }
    }
  }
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
