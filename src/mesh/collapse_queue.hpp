#pragma once
// The priority queue of edge collapses: a min-heap with four children per node (half the levels
// of a binary heap, the children next to each other in memory), of 16-byte entries.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace cloudforge::mesh::detail {

// key = (cost as float bits) << 32 | push number: non-negative floats order as their bits, and
// ties go to the earlier push, so the order depends only on the input. Keys are unique.
struct QueuedCollapse {
  std::uint64_t key = 0;
  std::uint32_t a = 0, b = 0;
  std::uint32_t pushed() const { return static_cast<std::uint32_t>(key); }
  static std::uint64_t make_key(double cost, std::uint32_t push) {
    const float rounded = static_cast<float>(cost);
    std::uint32_t bits = 0;
    std::memcpy(&bits, &rounded, sizeof bits);
    return (std::uint64_t{bits} << 32) | push;
  }
};

class CollapseQueue {
 public:
  bool empty() const { return items_.empty(); }
  std::size_t size() const { return items_.size(); }
  void clear() { items_.clear(); }
  void reserve(std::size_t n) { items_.reserve(n); }
  // Adds without ordering; heapify() must follow before the next push or pop.
  void append(const QueuedCollapse& q) { items_.push_back(q); }
  void heapify() {
    for (std::size_t i = items_.size() / 4 + 1; i-- > 0;) sift_down(i, items_[i]);
  }
  void push(const QueuedCollapse& q) {
    std::size_t i = items_.size();
    items_.push_back(q);
    while (i > 0) {
      const std::size_t parent = (i - 1) / 4;
      if (items_[parent].key <= q.key) break;
      items_[i] = items_[parent];
      i = parent;
    }
    items_[i] = q;
  }
  QueuedCollapse pop() {
    const QueuedCollapse top = items_.front();
    const QueuedCollapse last = items_.back();
    items_.pop_back();
    if (!items_.empty()) sift_down(0, last);
    return top;
  }

 private:
  void sift_down(std::size_t i, QueuedCollapse q) {
    const std::size_t n = items_.size();
    for (;;) {
      const std::size_t first = 4 * i + 1;
      if (first >= n) break;
      const std::size_t end = first + 4 < n ? first + 4 : n;
      std::size_t best = first;
      for (std::size_t c = first + 1; c < end; ++c)
        best = items_[c].key < items_[best].key ? c : best;
      if (items_[best].key >= q.key) break;
      items_[i] = items_[best];
      i = best;
    }
    items_[i] = q;
  }

  std::vector<QueuedCollapse> items_;
};

}  // namespace cloudforge::mesh::detail
