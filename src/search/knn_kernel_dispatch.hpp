#pragma once
// The entry point of each compiled variant of the all-points kNN kernel (knn_kernel.cpp).
#include <cstddef>
#include <cstdint>

#include "search/knn_kernel.hpp"
#include "search/knn_leaf_batch.hpp"

namespace cloudforge::detail {

using KnnSearchFn = void (*)(const KnnTreeView& tree, std::size_t leaves, std::size_t leaf,
                             std::size_t begin, std::size_t end, std::size_t width,
                             std::uint64_t* keys, Neighbor* out);

// The variant's search of points [begin, end) from leaf `leaf` on (see knn_search_range).
KnnSearchFn search_kernel(KnnKernel kernel);

}  // namespace cloudforge::detail
