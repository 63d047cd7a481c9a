#pragma once
// Private to search/: an allocator for the large per-point arrays of the index builds. Elements
// are default-initialized (no zeroing pass over memory about to be overwritten), and on Linux
// large blocks are mapped 2 MiB-aligned with MADV_HUGEPAGE: first-touch page faults otherwise
// cost as much as the sort itself (100 ms per 40 MB measured on a 2-core VM, 9 ms with huge
// pages), and blocks from the heap come back fresh whenever malloc has trimmed it (the table
// scene's kNN tree: 75k faults in 31 builds from the heap, 5k with huge pages). Small blocks stay
// on the heap, where reuse is free (the table scene's voxel grid is ~10% slower mapped).
#include <cstddef>
#include <cstdint>
#include <new>
#include <utility>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace cloudforge::search::detail {

// Blocks of huge_from bytes or more are mapped (4 MiB by default; the kNN tree's arrays, built
// anew for every search, from 512 KiB).
template <typename T, std::size_t huge_from = std::size_t{4} << 20>
struct BulkAllocator {
  using value_type = T;
  template <typename U>
  struct rebind {
    using other = BulkAllocator<U, huge_from>;
  };

  BulkAllocator() = default;
  template <typename U>
  BulkAllocator(const BulkAllocator<U, huge_from>&) {}  // NOLINT: allocators convert implicitly

  T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
#if defined(__linux__)
    if (bytes >= kHugeFrom) {
      const std::size_t mapped = round_up(bytes) + kHuge;
      void* raw =
          ::mmap(nullptr, mapped, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
      if (raw == MAP_FAILED) throw std::bad_alloc();
      // Keep the 2 MiB-aligned middle, unmap the rest.
      const auto start = reinterpret_cast<std::uintptr_t>(raw);
      const std::uintptr_t aligned = (start + kHuge - 1) & ~(std::uintptr_t{kHuge} - 1);
      if (aligned > start) ::munmap(raw, aligned - start);
      const std::uintptr_t end = aligned + round_up(bytes);
      if (start + mapped > end) ::munmap(reinterpret_cast<void*>(end), start + mapped - end);
      ::madvise(reinterpret_cast<void*>(aligned), round_up(bytes), MADV_HUGEPAGE);
      return reinterpret_cast<T*>(aligned);
    }
#endif
    return static_cast<T*>(::operator new (bytes, std::align_val_t{alignof(T)}));
  }

  void deallocate(T* p, std::size_t n) noexcept {
    const std::size_t bytes = n * sizeof(T);
#if defined(__linux__)
    if (bytes >= kHugeFrom) {
      ::munmap(p, round_up(bytes));
      return;
    }
#endif
    ::operator delete (p, std::align_val_t{alignof(T)});
  }

  // Default-initialization: trivial elements stay unwritten until the algorithm writes them.
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    if constexpr (sizeof...(Args) == 0) {
      ::new (static_cast<void*>(p)) U;
    } else {
      ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
  }

  template <typename U>
  bool operator==(const BulkAllocator<U, huge_from>&) const noexcept {
    return true;
  }

 private:
  static constexpr std::size_t kHuge = std::size_t{2} << 20;
  static constexpr std::size_t kHugeFrom = huge_from;
  static std::size_t round_up(std::size_t bytes) {
    return (bytes + kHuge - 1) & ~(kHuge - 1);
  }
};

template <typename T, std::size_t huge_from = std::size_t{4} << 20>
using BulkVector = std::vector<T, BulkAllocator<T, huge_from>>;

}  // namespace cloudforge::search::detail
