#pragma once
// Stable parallel LSD radix sort (private to search/): the one sort behind VoxelHashGrid and
// Octree. The result is the unique stable order, so it never depends on the thread count.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "cloudforge/core/parallel.hpp"

namespace cloudforge::search::detail {

// Sorts `data` stably by key(element), an unsigned value below 2^key_bits. `scratch` becomes the
// second buffer (n elements). Digits of at most 11 bits; a digit every element shares is skipped.
template <typename Vec, typename KeyFn>
void radix_sort(Vec& data, Vec& scratch, unsigned key_bits, KeyFn key) {
  using T = typename Vec::value_type;
  const std::size_t n = data.size();
  if (n < 2 || key_bits == 0) return;
  if (n < 4096) {
    std::stable_sort(data.begin(), data.end(),
                     [&](const T& a, const T& b) { return key(a) < key(b); });
    return;
  }
  const unsigned passes = (key_bits + 10) / 11;
  const unsigned digit_bits = (key_bits + passes - 1) / passes;
  const std::size_t buckets = std::size_t{1} << digit_bits;
  const std::uint64_t mask = buckets - 1;
  // Fixed chunks (independent of the thread count); each keeps its own histogram.
  const std::size_t chunk = std::max<std::size_t>(std::size_t{1} << 15, (n + 31) / 32);
  const std::size_t chunks = (n + chunk - 1) / chunk;
  scratch.resize(n);
  std::vector<std::size_t> counts(chunks * buckets);
  T* src = data.data();
  T* dst = scratch.data();
  for (unsigned pass = 0; pass < passes; ++pass) {
    const unsigned shift = pass * digit_bits;
    std::fill(counts.begin(), counts.end(), 0);
    // Accessors and constants copied by value: the counter and element stores below must not
    // force reloads through references they might alias.
    parallel_for(chunks, 1, [&, key, shift, mask, src](std::size_t cb, std::size_t ce) {
      for (std::size_t c = cb; c < ce; ++c) {
        std::size_t* h = counts.data() + c * buckets;
        const std::size_t hi = std::min(n, (c + 1) * chunk);
        for (std::size_t i = c * chunk; i < hi; ++i) ++h[(key(src[i]) >> shift) & mask];
      }
    });
    // Offsets bucket-major, chunk-minor: chunk c writes bucket b after chunks < c did.
    std::size_t sum = 0;
    bool one_bucket = false;
    for (std::size_t b = 0; b < buckets; ++b) {
      std::size_t bucket_total = 0;
      for (std::size_t c = 0; c < chunks; ++c) {
        std::size_t& x = counts[c * buckets + b];
        const std::size_t t = x;
        x = sum;
        sum += t;
        bucket_total += t;
      }
      if (bucket_total == n) one_bucket = true;
    }
    if (one_bucket) continue;  // every element has this digit: the order is unchanged
    parallel_for(chunks, 1, [&, key, shift, mask, src, dst](std::size_t cb, std::size_t ce) {
      for (std::size_t c = cb; c < ce; ++c) {
        std::size_t* h = counts.data() + c * buckets;
        const std::size_t hi = std::min(n, (c + 1) * chunk);
        for (std::size_t i = c * chunk; i < hi; ++i) {
          dst[h[(key(src[i]) >> shift) & mask]++] = src[i];
        }
      }
    });
    std::swap(src, dst);
  }
  if (src != data.data()) data.swap(scratch);
}

}  // namespace cloudforge::search::detail
