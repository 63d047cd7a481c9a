#pragma once
// Neighbour lists of many queries built in parallel and deterministically (internal to search/).
#include <algorithm>
#include <cstddef>
#include <vector>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/search/kdtree.hpp"

namespace cloudforge::search::detail {

// Calls search(q, found) for every q in [0, n) in parallel chunks of `chunk` queries; each chunk
// fills its own lists and the chunks are concatenated in order, so the output never depends on
// the thread count.
template <typename Search>
NeighborLists batch_neighbors(std::size_t n, std::size_t chunk, const Search& search) {
  const std::size_t chunks = (n + chunk - 1) / chunk;
  std::vector<NeighborLists> parts(chunks);
  parallel_for(chunks, 1, [&](std::size_t cb, std::size_t ce) {
    std::vector<Neighbor> found;
    for (std::size_t c = cb; c < ce; ++c) {
      NeighborLists& part = parts[c];
      for (std::size_t q = c * chunk, e = std::min(n, q + chunk); q < e; ++q) {
        search(q, found);
        part.items.insert(part.items.end(), found.begin(), found.end());
        part.offsets.push_back(part.items.size());
      }
    }
  });
  NeighborLists all;
  std::size_t total = 0;
  for (const auto& p : parts) total += p.items.size();
  all.items.reserve(total);
  all.offsets.reserve(n + 1);
  for (const auto& p : parts) {
    const std::size_t base = all.items.size();
    for (std::size_t i = 1; i < p.offsets.size(); ++i) all.offsets.push_back(base + p.offsets[i]);
    all.items.insert(all.items.end(), p.items.begin(), p.items.end());
  }
  return all;
}

}  // namespace cloudforge::search::detail
