// libFuzzer entry for the LOD cache reader: any bytes give a tree whose every range and index is
// in bounds, or a miss with a reason; never a crash. The key is taken from the input's own header
// (so mutations get past the key check) with the cloud capped, as a real cloud's size would be.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>
#include <string>

#include "cloudforge/viewer/lod_cache.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cloudforge::viewer;
  const auto bytes = std::as_bytes(std::span(data, size));
  LodCacheKey key;
  if (size >= 72) {
    std::uint32_t grid = 0;
    std::memcpy(&grid, data + 12, 4);
    std::memcpy(&key.options.max_leaf_points, data + 16, 8);
    std::memcpy(&key.content_hash, data + 24, 8);
    std::memcpy(&key.file_size, data + 32, 8);
    std::memcpy(&key.cloud_size, data + 40, 8);
    key.options.grid_resolution = grid;
    if (key.cloud_size > (1u << 20)) key.cloud_size = 1u << 20;
  }
  std::string why;
  const auto tree = decode_lod_cache(bytes, key, &why);
  if (!tree) {
    if (why.empty()) std::abort();  // a miss always says why
    return 0;
  }
  // What the server does with a tree: every node's points read through the indices.
  std::size_t sum = 0;
  for (const LodNode& n : tree->nodes) {
    for (std::uint32_t k = n.begin; k < n.end; ++k) {
      if (tree->indices.at(k) >= key.cloud_size) std::abort();
      sum += tree->indices[k];
    }
    for (const std::uint32_t c : n.children) {
      if (c >= tree->nodes.size() || tree->nodes[c].parent >= tree->nodes.size()) std::abort();
    }
  }
  volatile std::size_t keep = sum;  // the reads above are not optimised away
  (void)keep;
  return 0;
}
