#include "search/knn_kernel.hpp"

#include "cloudforge/core/error.hpp"
#include "search/knn_kernel_dispatch.hpp"
#include "search/knn_leaf_batch.hpp"

namespace cloudforge::search::detail {
namespace {

void search_portable(const KnnSearchRequest& r) {
  knn_search_range<false>(r);
}
void search_branch_free(const KnnSearchRequest& r) {
  knn_search_range<true>(r);
}

// GCC only: clang (14) knows no x86-64-vN names in __builtin_cpu_supports, so a clang build (the
// fuzz targets) keeps the portable and branch-free variants.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define CLOUDFORGE_KNN_X86_VARIANTS 1
// The same kernel compiled for wider vectors (the library itself targets baseline x86-64); the
// library is built with -ffp-contract=off, so FMA in these targets changes no result.
[[gnu::target("arch=x86-64-v3")]] void search_avx2(const KnnSearchRequest& r) {
  knn_search_range<true>(r);
}
[[gnu::target("arch=x86-64-v4")]] void search_avx512(const KnnSearchRequest& r) {
  knn_search_range<true>(r);
}
#endif

bool cpu_runs(KnnKernel kernel) {
#ifdef CLOUDFORGE_KNN_X86_VARIANTS
  if (kernel == KnnKernel::Avx2) return __builtin_cpu_supports("x86-64-v3") != 0;
  if (kernel == KnnKernel::Avx512) return __builtin_cpu_supports("x86-64-v4") != 0;
  return true;
#else
  return kernel == KnnKernel::Portable || kernel == KnnKernel::BranchFree;
#endif
}

std::optional<KnnKernel> forced;

}  // namespace

std::vector<KnnKernel> available_knn_kernels() {
  std::vector<KnnKernel> out;
  for (KnnKernel k :
       {KnnKernel::Portable, KnnKernel::BranchFree, KnnKernel::Avx2, KnnKernel::Avx512}) {
    if (cpu_runs(k)) out.push_back(k);
  }
  return out;
}

void force_knn_kernel(std::optional<KnnKernel> kernel) {
  if (kernel && !cpu_runs(*kernel)) {
    throw InvalidArgument("kernel", "this CPU cannot run the forced kNN kernel variant");
  }
  forced = kernel;
}

KnnKernel knn_kernel_for(std::size_t width) {
  if (forced) return *forced;
  static const KnnKernel widest = cpu_runs(KnnKernel::Avx512) ? KnnKernel::Avx512
                                  : cpu_runs(KnnKernel::Avx2) ? KnnKernel::Avx2
                                                              : KnnKernel::Portable;
  // Without vectors a long row is cheaper to shift only as far as the new key goes.
  if (widest == KnnKernel::Portable && width <= 16) return KnnKernel::BranchFree;
  return widest;
}

KnnSearchFn search_kernel(KnnKernel kernel) {
  switch (kernel) {
#ifdef CLOUDFORGE_KNN_X86_VARIANTS
    case KnnKernel::Avx512:
      return search_avx512;
    case KnnKernel::Avx2:
      return search_avx2;
#endif
    case KnnKernel::BranchFree:
      return search_branch_free;
    default:
      return search_portable;
  }
}

}  // namespace cloudforge::search::detail
