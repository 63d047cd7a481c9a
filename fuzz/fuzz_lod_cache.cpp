// libFuzzer entry for the LOD cache reader: any bytes give contents whose every node range and
// blob is in bounds, or a miss with a reason; never a crash. The key is taken from the input's
// own header (so mutations get past the key check).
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
  const LodCacheKey key = peek_lod_cache_key(bytes).value_or(LodCacheKey{});
  std::string why;
  const auto contents = decode_lod_cache(bytes, key, &why);
  if (!contents) {
    if (why.empty()) std::abort();  // a miss always says why
    return 0;
  }
  // What the server does: each node's blob read (its hash checked) and its header looked at.
  const LodTree& tree = contents->tree;
  if (contents->blobs.size() != tree.nodes.size()) std::abort();
  std::size_t sum = 0;
  for (std::size_t i = 0; i < tree.nodes.size(); ++i) {
    const BlobRange& blob = contents->blobs[i];
    if (blob.offset > size || blob.size > size - blob.offset || blob.size < 16) std::abort();
    if (blob.size != point_blob_size(tree.nodes[i].point_count(), contents->layout)) std::abort();
    sum += check_node_blob(bytes, blob);
    sum += data[blob.offset + blob.size - 1];
    for (const std::uint32_t c : tree.nodes[i].children) {
      if (c >= tree.nodes.size() || tree.nodes[c].parent != i) std::abort();
    }
  }
  sum += contents->info.dump().size() + contents->layout.fields.size();
  volatile std::size_t keep = sum;  // the reads above are not optimised away
  (void)keep;
  return 0;
}
