#pragma once
// The LOD tree of a big file kept on disk, so a second `view` of it skips the build. A cache
// file is valid only for the exact bytes it was built from (content hash and size), the same
// LOD options and this format version; anything else, or any damage, makes it a miss.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "cloudforge/viewer/lod_octree.hpp"

namespace cloudforge::viewer {

struct LodCacheKey {
  std::uint64_t content_hash = 0;  // content_hash() of the source file
  std::uint64_t file_size = 0;     // bytes
  std::uint64_t cloud_size = 0;    // points read from it (every index must be below)
  LodOptions options;
};

// The cache file's bytes: a header with the key, the nodes, the indices, a checksum.
std::vector<std::byte> encode_lod_cache(const LodTree& tree, const LodCacheKey& key);

// The tree, or nullopt with the reason in *why (format, key mismatch, truncation, a bad size,
// range or index). Checks everything the viewer relies on: ranges tile the indices, each index
// is below cloud_size and used once, parents come first, boxes are finite.
std::optional<LodTree> decode_lod_cache(std::span<const std::byte> bytes, const LodCacheKey& key,
                                        std::string* why);

// Where the cache of `file` goes: `.NAME.cloudforge-lod` beside it when that folder is writable,
// else $XDG_CACHE_HOME/cloudforge (or ~/.cache/cloudforge) under a name from its full path.
std::filesystem::path lod_cache_beside(const std::filesystem::path& file);
std::filesystem::path lod_cache_in_user_dir(const std::filesystem::path& file);

struct CachedLod {
  LodTree tree;
  bool from_cache = false;
  std::vector<std::string> notes;  // one line each: why a cache was ignored or not written
};

// The LOD tree of `file` (whose points are `points`): read from its cache when one matches,
// else built and written to the first writable cache place (atomically: a temporary file
// renamed over it). A bad cache file is ignored with a note and replaced, never trusted.
// $CLOUDFORGE_LOD_CACHE: "beside" (the default: beside the file, else the user folder), "user"
// (only the user folder: for read-only or shared data) or "off" (build, read and write nothing).
CachedLod cached_lod_tree(const std::filesystem::path& file,
                          std::span<const Eigen::Vector3f> points, const LodOptions& options);

}  // namespace cloudforge::viewer
