#pragma once
// Allocation of large fresh arrays (internal to the library: readers, search tables).
#include <cstddef>
#include <cstdint>
#include <vector>

#include <sys/mman.h>

namespace cloudforge::core::detail {

// Asks for transparent huge pages on a large fresh array before its first touch: page faults
// otherwise dominate a binary read (10M points: ~320 ms of faults vs ~11 ms on a 2-core VM).
inline void advise_huge_pages(const void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t{1} << 21;
  if (data == nullptr || bytes < 2 * kHuge) return;
  const auto begin = (reinterpret_cast<std::uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
  const auto end = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(kHuge - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

// reserve() maps the memory without touching it, so the advice applies before resize() fills it.
template <typename T>
void allocate_array(std::vector<T>& v, std::size_t n) {
  v.reserve(n);
  advise_huge_pages(v.data(), n * sizeof(T));
  v.resize(n);
}

// assign(n, value) into memory advised for huge pages before its first touch.
template <typename T>
void assign_array(std::vector<T>& v, std::size_t n, const T& value) {
  if (v.capacity() < n) {
    std::vector<T>().swap(v);
    v.reserve(n);
    advise_huge_pages(v.data(), n * sizeof(T));
  }
  v.assign(n, value);
}

}  // namespace cloudforge::core::detail
