#include "features/neighborhood_blocks.hpp"

#include <algorithm>

#include "cloudforge/core/parallel.hpp"
#include "search/spatial_order.hpp"

namespace cloudforge::features::detail {

NeighborhoodBlocks::NeighborhoodBlocks(std::span<const Eigen::Vector3f> points,
                                       const Neighborhood& hood)
    : points_(points), hood_(hood) {
  hood.validate();
  if (hood.k > 0) {
    knn_ = std::make_unique<AllPointsKnn>(points);
    size_ = knn_->size();
  } else {
    tree_ = std::make_unique<KdTree>(points);
    order_ = search::detail::spatial_order(points);
    size_ = order_.size();
  }
}

NeighborLists NeighborhoodBlocks::block(std::size_t begin, std::size_t end,
                                        std::vector<std::uint32_t>& ids) const {
  const std::size_t n = end - begin;
  ids.resize(n);
  if (tree_) {
    std::vector<Eigen::Vector3f> queries(n);
    for (std::size_t q = 0; q < n; ++q) {
      ids[q] = order_[begin + q];
      queries[q] = points_[ids[q]];
    }
    return tree_->search_all(queries, hood_);
  }
  const std::size_t w = knn_->width(hood_.k);
  NeighborLists lists;
  lists.items.resize(n * w);
  // Chunks start where the search's leaves do: a leaf split between two chunks is searched twice.
  constexpr std::size_t kChunk = 256;
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  auto edge = [&](std::size_t c) {
    return c == 0 ? begin : c == chunks ? end : std::max(begin, knn_->align(begin + c * kChunk));
  };
  parallel_for(chunks, 1, [&](std::size_t cb, std::size_t ce) {
    for (std::size_t c = cb; c < ce; ++c) {
      const std::size_t b = edge(c), e = edge(c + 1);
      knn_->search(b, e, hood_.k, lists.items.data() + (b - begin) * w);
      for (std::size_t j = b; j < e; ++j) ids[j - begin] = knn_->point_of(j);
    }
  });
  lists.offsets.resize(n + 1);
  if (hood_.radius == 0) {
    for (std::size_t q = 0; q <= n; ++q) lists.offsets[q] = q * w;
    return lists;
  }
  // Hybrid: keep each list's neighbours within the radius, compacting in place.
  const float r2 = hood_.radius * hood_.radius;
  std::size_t kept = 0;
  for (std::size_t q = 0; q < n; ++q) {
    for (std::size_t i = q * w; i < (q + 1) * w && lists.items[i].squared_distance <= r2; ++i) {
      lists.items[kept++] = lists.items[i];
    }
    lists.offsets[q + 1] = kept;
  }
  lists.items.resize(kept);
  return lists;
}

}  // namespace cloudforge::features::detail
