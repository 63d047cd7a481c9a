#pragma once
// The project's one parallel backend (oneTBB behind this header) and its global thread limit.
#include <cstddef>
#include <functional>
#include <vector>

namespace cloudforge {

// Sets the maximum number of worker threads for every algorithm (0 = all hardware threads).
void set_thread_limit(std::size_t threads);
// The current limit (the hardware thread count when unset).
std::size_t thread_limit();

// Calls body(begin, end) on disjoint sub-ranges covering [0, n), in parallel. Chunks are at least
// `grain` long. body must not depend on how the range is split.
void parallel_for(std::size_t n, std::size_t grain,
                  const std::function<void(std::size_t begin, std::size_t end)>& body);

// Runs a() and b() concurrently (when a worker is free) and returns when both are done.
void parallel_invoke(const std::function<void()>& a, const std::function<void()>& b);

// Deterministic reduction: [0, n) is cut into fixed chunks of `chunk` elements (independent of the
// thread count), each chunk is mapped to a partial result in parallel, and partials are combined
// left to right, so floating-point sums give the same bits whatever the thread count.
template <typename T, typename Map, typename Combine>
T parallel_reduce(std::size_t n, std::size_t chunk, T identity, Map map, Combine combine) {
  if (n == 0) return identity;
  if (chunk == 0) chunk = 1;
  const std::size_t chunks = (n + chunk - 1) / chunk;
  std::vector<T> partial(chunks, identity);
  parallel_for(chunks, 1, [&](std::size_t b, std::size_t e) {
    for (std::size_t c = b; c < e; ++c) {
      const std::size_t lo = c * chunk;
      const std::size_t hi = lo + chunk < n ? lo + chunk : n;
      partial[c] = map(lo, hi);
    }
  });
  T result = identity;
  for (T& p : partial) result = combine(result, p);
  return result;
}

}  // namespace cloudforge
