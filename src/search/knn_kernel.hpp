#pragma once
// Which compiled variant of the all-points kNN search runs. Every variant gives the same results
// bit for bit (integer keys, the same float operations, no FMA contraction); they differ only in
// speed. The choice is made once from the CPU; tests force each variant the CPU can run.
#include <optional>
#include <vector>

namespace cloudforge::search::detail {

enum class KnnKernel {
  Portable,    // baseline x86-64 (or any CPU): sorted insertion that stops at its place
  BranchFree,  // baseline ISA, branch-free insertion: faster for short rows (k <= 16)
  Avx2,        // x86-64-v3: branch-free insertion, vectorised
  Avx512,      // x86-64-v4: branch-free insertion, vectorised
};

// The variants this CPU can run, slowest first.
std::vector<KnnKernel> available_knn_kernels();
// Forces a variant (nullopt: back to the automatic choice); throws InvalidArgument for one this
// CPU cannot run. For tests: not thread-safe.
void force_knn_kernel(std::optional<KnnKernel> kernel);
// The variant a search of rows of `width` neighbours uses now.
KnnKernel knn_kernel_for(std::size_t width);

}  // namespace cloudforge::search::detail
