#pragma once
// The search kernel of AllPointsKnn: all points of one leaf searched together. Instantiated once
// per instruction set in knn_kernel.cpp (all_points_knn.cpp uses its types); everything here is
// forced inline so that each variant is compiled whole for its own target.
#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "cloudforge/search/kdtree.hpp"

namespace cloudforge::search::detail {

#define CLOUDFORGE_KNN_INLINE [[gnu::always_inline]] inline

// Leaves hold at most this many points (or copies of one point; each distinct position is
// stored once): few enough to prune well and for a 32-bit candidate mask, enough that a leaf's
// distances vectorise.
constexpr std::size_t kKnnLeafMax = 32;
static_assert(kKnnLeafMax <= 32, "candidate masks are 32-bit");
// The deepest a leaf can lie (all_points_knn.cpp: 64 middle-of-box levels, 64 levels of count
// splits that keep copies together, then plain count splits of at most 2^32 points into leaves
// of 32: 27 levels); the search's stack holds depth + 1 nodes.
constexpr std::size_t kKnnMidpointDepth = 64;
constexpr std::size_t kKnnGroupDepth = 64;
constexpr std::size_t kKnnMaxDepth = kKnnMidpointDepth + kKnnGroupDepth + 27;

struct KnnBox {
  float lo[3], hi[3];
};

// The tree as the kernel reads it (built in all_points_knn.cpp): nodes in one array, children in
// adjacent pairs (left odd, right even), leaves numbered in the order their points are stored.
struct KnnTreeView {
  const float *xs, *ys, *zs;        // distinct positions leaf by leaf
  const std::uint32_t* ids;         // the smallest id (position in the input) at each
  const std::uint32_t* copy_begin;  // position u's ids: point_ids[copy_begin[u], [u + 1])
  const std::uint32_t* point_ids;   // every id by position, ascending within one
  const KnnBox* boxes;              // tight bounds of every node's points
  const std::uint32_t* child;       // a node's left child (right = left + 1); 0: a leaf
  const std::uint32_t* parent;      // a node's parent
  const std::uint32_t* node_leaf;   // a leaf node's leaf number
  const std::uint32_t* leaf_node;   // leaf l's node
  const std::uint32_t* leaf_begin;  // leaf l holds positions [leaf_begin[l], [l + 1])
  std::size_t leaves;               // number of leaves
};

// One call of a kernel variant: the k nearest (rows of `width`) of the search-ordered points
// [begin, end) (indices into point_ids), whose first leaf is `leaf`, written as in
// AllPointsKnn::search; `keys` is scratch of kKnnLeafMax rows.
struct KnnSearchRequest {
  const KnnTreeView* tree;
  std::size_t leaf, begin, end, width;
  std::uint64_t* keys;
  Neighbor* out;
};

// A lower bound of squared_distance(p, q) for every p in the box, computed with the same float
// operations in the same order: float rounding is monotone, so the bound holds to the last bit
// and pruning a box whose bound exceeds the k-th distance never loses a point, ties included.
CLOUDFORGE_KNN_INLINE float knn_box_distance(const KnnBox& b, float qx, float qy, float qz) {
  const float dx = qx < b.lo[0] ? b.lo[0] - qx : (qx > b.hi[0] ? qx - b.hi[0] : 0.0f);
  const float dy = qy < b.lo[1] ? b.lo[1] - qy : (qy > b.hi[1] ? qy - b.hi[1] : 0.0f);
  const float dz = qz < b.lo[2] ? b.lo[2] - qz : (qz > b.hi[2] ? qz - b.hi[2] : 0.0f);
  return dx * dx + dy * dy + dz * dz;
}

// A lower bound of knn_box_distance(b, q) for every q in the box a, by the same monotonicity.
CLOUDFORGE_KNN_INLINE float knn_box_gap(const KnnBox& a, const KnnBox& b) {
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
CLOUDFORGE_KNN_INLINE std::uint64_t knn_key(float squared_distance, std::uint32_t index) {
  return std::uint64_t{std::bit_cast<std::uint32_t>(squared_distance)} << 32 | index;
}

CLOUDFORGE_KNN_INLINE float knn_key_distance(std::uint64_t key) {
  return std::bit_cast<float>(std::uint32_t(key >> 32));
}

// An empty slot: the key of an infinite distance with an index no point has (ids are below
// 2^32 - 1), so the k-th distance of a row not yet full reads as infinity.
constexpr std::uint64_t kKnnEmpty = std::uint64_t{0x7F800000u} << 32 | 0xFFFFFFFFu;

// The searches of every point of one leaf at once. They share one walk of the tree (a node is
// entered while it may hold a neighbour of any of them, by box-to-box distance), and each leaf
// met is a small dense block of distances; every query keeps its own sorted k best and exact
// k-th distance, so results are those of separate searches.
template <bool kBranchFree>
struct KnnLeafBatch {
  const KnnTreeView* tree = nullptr;
  std::size_t width = 0;
  std::size_t count = 0;  // the queries: positions [first, first + count) of the leaf
  std::size_t first = 0;
  KnnBox box{};
  std::uint64_t* keys = nullptr;  // count rows of width keys, sorted, kKnnEmpty until filled
  float worst[kKnnLeafMax];       // each query's k-th distance so far (inf until it has k)
  float any_worst = 0;            // the largest of them: bounds the shared walk

  CLOUDFORGE_KNN_INLINE void offer(std::size_t q, std::uint64_t key) {
    std::uint64_t* row = keys + q * width;
    if constexpr (kBranchFree) {
      // Entry i becomes the i-th smallest of the row and the key; a key not below the last
      // entry leaves the row as it was. Data-parallel over the row: no mispredicted exit.
      for (std::size_t i = width - 1; i > 0; --i) {
        const std::uint64_t kept = row[i] < key ? row[i] : key;
        row[i] = row[i - 1] > kept ? row[i - 1] : kept;
      }
      row[0] = row[0] < key ? row[0] : key;
    } else {
      if (key >= row[width - 1]) return;
      std::size_t i = width - 1;
      for (; i > 0 && row[i - 1] > key; --i) row[i] = row[i - 1];
      row[i] = key;
    }
    worst[q] = knn_key_distance(row[width - 1]);
  }

  // The copies after the first at position u, ids ascending, until one is not among the k best.
  CLOUDFORGE_KNN_INLINE void offer_copies(std::size_t q, float d, std::size_t u) {
    const KnnTreeView& t = *tree;
    const std::uint64_t* row = keys + q * width;
    for (std::size_t c = t.copy_begin[u] + 1; c < t.copy_begin[u + 1]; ++c) {
      const std::uint64_t key = knn_key(d, t.point_ids[c]);
      if (key >= row[width - 1]) break;
      offer(q, key);
    }
  }

  CLOUDFORGE_KNN_INLINE void scan_leaf(std::size_t leaf) {
    const KnnTreeView& t = *tree;
    const std::size_t b = t.leaf_begin[leaf], n = t.leaf_begin[leaf + 1] - b;
    const KnnBox& leaf_box = t.boxes[t.leaf_node[leaf]];
    const bool copies = t.copy_begin[b + n] - t.copy_begin[b] != n;
    for (std::size_t q = 0; q < count; ++q) {
      const std::size_t j = first + q;
      const float qx = t.xs[j], qy = t.ys[j], qz = t.zs[j];
      const float bound = worst[q];
      if (knn_box_distance(leaf_box, qx, qy, qz) > bound) continue;
      float d[kKnnLeafMax];
      // Same operations as squared_distance(point, query): bit-identical to KdTree's results.
      for (std::size_t i = 0; i < n; ++i) {
        const float dx = t.xs[b + i] - qx, dy = t.ys[b + i] - qy, dz = t.zs[b + i] - qz;
        d[i] = dx * dx + dy * dy + dz * dz;
      }
      if constexpr (kBranchFree) {
        // The candidates within the bound as a bit mask (a vector compare), then offered one by
        // one: a candidate the bound has since dropped below is a no-op offer.
        std::uint32_t mask = 0;
        for (std::size_t i = 0; i < n; ++i) mask |= std::uint32_t(d[i] <= bound) << i;
        for (; mask != 0; mask &= mask - 1) {
          const std::size_t i = std::size_t(__builtin_ctz(mask));
          offer(q, knn_key(d[i], t.ids[b + i]));
          if (copies) offer_copies(q, d[i], b + i);
        }
      } else {
        for (std::size_t i = 0; i < n; ++i) {
          if (d[i] <= worst[q]) {
            offer(q, knn_key(d[i], t.ids[b + i]));
            if (copies) offer_copies(q, d[i], b + i);
          }
        }
      }
    }
    float largest = worst[0];
    for (std::size_t q = 1; q < count; ++q) largest = worst[q] > largest ? worst[q] : largest;
    any_worst = largest;
  }

  // Every leaf under `node` that may hold a neighbour of the batch, nearer child first; a node
  // is tested again when taken from the stack, against the bound as it is by then.
  CLOUDFORGE_KNN_INLINE void descend(std::size_t node) {
    const KnnTreeView& t = *tree;
    struct Pending {
      std::size_t node;
      float gap;
    };
    Pending stack[kKnnMaxDepth + 1];  // one pending sibling per level below `node`, and `node`
    std::size_t top = 0;
    stack[top++] = {node, 0.0f};
    while (top > 0) {
      const Pending p = stack[--top];
      if (p.gap > any_worst) continue;
      if (t.child[p.node] == 0) {
        scan_leaf(t.node_leaf[p.node]);
        continue;
      }
      const std::size_t l = t.child[p.node], r = l + 1;
      const float dl = knn_box_gap(box, t.boxes[l]), dr = knn_box_gap(box, t.boxes[r]);
      if (dl <= dr) {
        stack[top++] = {r, dr};
        stack[top++] = {l, dl};
      } else {
        stack[top++] = {l, dl};
        stack[top++] = {r, dr};
      }
    }
  }

  // Walks up from the leaf, entering each sibling that may hold a neighbour of the batch.
  CLOUDFORGE_KNN_INLINE void walk_up(std::size_t leaf) {
    const KnnTreeView& t = *tree;
    for (std::size_t node = t.leaf_node[leaf]; node > 0; node = t.parent[node]) {
      const std::size_t sibling = node % 2 == 1 ? node + 1 : node - 1;
      if (knn_box_gap(box, t.boxes[sibling]) <= any_worst) descend(sibling);
    }
  }

  // The leaf's own points first (a tight bound at once), then the siblings on the way up.
  CLOUDFORGE_KNN_INLINE void search_leaf(std::size_t leaf) {
    const KnnTreeView& t = *tree;
    first = t.leaf_begin[leaf];
    count = t.leaf_begin[leaf + 1] - first;
    box = t.boxes[t.leaf_node[leaf]];
    for (std::size_t i = 0; i < count * width; ++i) keys[i] = kKnnEmpty;
    for (std::size_t q = 0; q < count; ++q) worst[q] = std::numeric_limits<float>::infinity();
    scan_leaf(leaf);
    walk_up(leaf);
  }
};

// Runs a request (see KnnSearchRequest).
template <bool kBranchFree>
CLOUDFORGE_KNN_INLINE void knn_search_range(const KnnSearchRequest& r) {
  // Locals: the stores below must not force reloads through the request.
  const KnnTreeView& tree = *r.tree;
  const std::size_t begin = r.begin, end = r.end, width = r.width;
  std::uint64_t* const keys = r.keys;
  Neighbor* const out = r.out;
  KnnLeafBatch<kBranchFree> batch;
  batch.tree = &tree;
  batch.width = width;
  batch.keys = keys;
  for (std::size_t leaf = r.leaf;
       leaf < tree.leaves && tree.copy_begin[tree.leaf_begin[leaf]] < end; ++leaf) {
    batch.search_leaf(leaf);
    // Every copy of a position gets the position's list.
    for (std::size_t q = 0; q < batch.count; ++q) {
      const std::size_t u = batch.first + q;
      const std::size_t from = begin > tree.copy_begin[u] ? begin : tree.copy_begin[u];
      const std::size_t to = end < tree.copy_begin[u + 1] ? end : tree.copy_begin[u + 1];
      const std::uint64_t* row = keys + q * width;
      for (std::size_t j = from; j < to; ++j) {
        Neighbor* dst = out + (j - begin) * width;
        for (std::size_t i = 0; i < width; ++i) {
          dst[i] = {static_cast<std::uint32_t>(row[i]), knn_key_distance(row[i])};
        }
      }
    }
  }
}

#undef CLOUDFORGE_KNN_INLINE

}  // namespace cloudforge::search::detail
