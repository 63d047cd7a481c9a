#pragma once
// The k nearest neighbours of every point of a cloud at once (the kNN graph), the search behind
// outlier removal, normals and orientation. Same results as KdTree::knn for each point (nearest
// first, ties by index, exact to the last bit) but several times faster: the tree is built for
// these queries (points stored leaf by leaf; the points of a leaf are searched together, in one
// walk up from their leaf), with no per-query allocation. Copies of a point are stored and
// searched once (their lists are equal), so repeated points cost no more than one.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/search/kdtree.hpp"

namespace cloudforge {

class AllPointsKnn {
 public:
  // Indexes the finite points of `points` (which must outlive this object). O(n log n), parallel.
  explicit AllPointsKnn(std::span<const Eigen::Vector3f> points);
  ~AllPointsKnn();
  AllPointsKnn(const AllPointsKnn&) = delete;
  AllPointsKnn& operator=(const AllPointsKnn&) = delete;

  // Number of indexed (finite) points.
  std::size_t size() const;
  // Neighbours each query gets for a request of k: min(k, size()).
  std::size_t width(std::size_t k) const { return k < size() ? k : size(); }
  // Position in `points` of the j-th point in search order (a spatially coherent order).
  std::uint32_t point_of(std::size_t j) const;
  // The start of the run of points searched together that holds j (size() past the end): ranges
  // that start and end there waste no work.
  std::size_t align(std::size_t j) const;
  // The k nearest of the search-ordered points j in [begin, end): the list of j (nearest first,
  // ties by index; the point itself, or an equal point of lower index, first) is written to
  // out[(j - begin) * width(k) ...]. Thread-safe.
  void search(std::size_t begin, std::size_t end, std::size_t k, Neighbor* out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Calls body(point, neighbours) for every finite point, in parallel, with its k nearest (itself
// included); `point` indexes the cloud. Batches report progress and honour cancellation.
template <typename Body>
void for_each_knn(const AllPointsKnn& knn, std::size_t k, const Progress& progress,
                  const char* message, Body&& body) {
  constexpr std::size_t kBatch = 1 << 16, kChunk = 256;
  const std::size_t m = knn.size(), w = knn.width(k);
  for (std::size_t lo = 0, hi = 0; lo < m; lo = hi) {
    progress.check_cancelled();
    hi = knn.align(lo + kBatch);
    parallel_for((hi - lo + kChunk - 1) / kChunk, 1, [&](std::size_t cb, std::size_t ce) {
      std::vector<Neighbor> lists;
      for (std::size_t c = cb; c < ce; ++c) {
        const std::size_t b = c == 0 ? lo : knn.align(lo + c * kChunk);
        const std::size_t e = std::min(hi, knn.align(lo + (c + 1) * kChunk));
        lists.resize((e - b) * w);
        knn.search(b, e, k, lists.data());
        for (std::size_t j = b; j < e; ++j) {
          body(static_cast<std::size_t>(knn.point_of(j)),
               std::span<const Neighbor>(lists.data() + (j - b) * w, w));
        }
      }
    });
    progress.update(double(hi) / double(m), message);
  }
  progress.check_cancelled();
}

// The k nearest of every point as lists in the cloud's order (non-finite points: empty lists).
NeighborLists knn_all(std::span<const Eigen::Vector3f> points, std::size_t k,
                      const Progress& progress = {});

}  // namespace cloudforge
