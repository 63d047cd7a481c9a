#pragma once
// A union-find that many threads may unite in at once (lock-free, compare-and-swap). A set's
// root is always its smallest element, so the final sets and roots depend only on which pairs
// were united, never on their order or the thread count.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "cloudforge/core/parallel.hpp"

namespace cloudforge::segmentation::detail {

class ConcurrentUnionFind {
 public:
  explicit ConcurrentUnionFind(std::size_t n) : parent_(n) {
    parallel_for(n, 1 << 16, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        parent_[i].store(static_cast<std::uint32_t>(i), std::memory_order_relaxed);
      }
    });
  }

  // The root of x's set, halving the path on the way (a benign race: parents only ever move to
  // smaller elements of the same set).
  std::uint32_t find(std::uint32_t x) {
    std::uint32_t p = parent_[x].load(std::memory_order_acquire);
    while (p != x) {
      const std::uint32_t gp = parent_[p].load(std::memory_order_acquire);
      if (gp != p) parent_[x].compare_exchange_weak(p, gp, std::memory_order_acq_rel);
      x = p;
      p = parent_[x].load(std::memory_order_acquire);
    }
    return x;
  }

  // Joins the sets of a and b: the larger root is linked below the smaller one.
  void unite(std::uint32_t a, std::uint32_t b) {
    while (true) {
      a = find(a);
      b = find(b);
      if (a == b) return;
      if (a < b) std::swap(a, b);
      std::uint32_t expected = a;  // a is still a root unless another thread linked it first
      if (parent_[a].compare_exchange_strong(expected, b, std::memory_order_acq_rel)) return;
    }
  }

  std::size_t size() const { return parent_.size(); }

 private:
  std::vector<std::atomic<std::uint32_t>> parent_;
};

}  // namespace cloudforge::segmentation::detail
