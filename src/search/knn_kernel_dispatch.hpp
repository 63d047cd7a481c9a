#pragma once
// The entry point of each compiled variant of the all-points kNN kernel (knn_kernel.cpp).
#include "search/knn_kernel.hpp"
#include "search/knn_leaf_batch.hpp"

namespace cloudforge::search::detail {

using KnnSearchFn = void (*)(const KnnSearchRequest& request);

// The variant's search (see KnnSearchRequest).
KnnSearchFn search_kernel(KnnKernel kernel);

}  // namespace cloudforge::search::detail
