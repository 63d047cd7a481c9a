#pragma once
// A big cloud's LOD tree kept on disk with everything its page is served from: per node the
// point blob the browser gets (positions, colours, normals, fields, in node order) and the layer
// info. A second `view` of the same file serves straight from the mapped cache without reading
// the source. A cache is trusted when the source's size, mtime and inode are those it was made
// from; when they differ the source is re-hashed and the cache kept only if the content hash is
// the one it holds. Anything else, or any damage, makes it a miss that is rebuilt.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cloudforge/viewer/geometry_encoding.hpp"
#include "cloudforge/viewer/lod_octree.hpp"

namespace cloudforge::viewer {

// What says, without reading a file, that it has not changed since it was hashed.
struct SourceStamp {
  std::uint64_t mtime_ns = 0;
  std::uint64_t inode = 0;
  std::uint64_t device = 0;
  bool operator==(const SourceStamp&) const = default;
};

struct LodCacheKey {
  std::uint64_t content_hash = 0;  // content_hash() of the source file: its identity
  std::uint64_t file_size = 0;     // bytes
  SourceStamp stamp;               // when the hash was taken (not checked by decode_lod_cache)
  LodOptions options;
};

// Writes node `node`'s point blob into `out` (sized by point_blob_size for its point count).
using NodeBlobWriter = std::function<void(std::size_t node, std::span<std::byte> out)>;

// The cache file's bytes: a header (key, counts, checksum), node records (box, range, where its
// blob is and its hash), the layer info as JSON text, then the node blobs. `info` must describe
// `layout` (info_json of the layer); the tree's indices are not kept (the blobs hold the points).
std::vector<std::byte> encode_lod_cache(const LodTree& tree, const LodCacheKey& key,
                                        const nlohmann::json& info, const PointLayout& layout,
                                        const NodeBlobWriter& write_blob);

// A node blob's place in the cache bytes and the hash its bytes must have.
struct BlobRange {
  std::size_t offset = 0, size = 0;
  std::uint64_t hash = 0;
};

struct LodCacheContents {
  LodTree tree;                  // nodes only: indices is empty, point_count the blobs' total
  nlohmann::json info;           // the layer info as the cold open made it
  PointLayout layout;            // read back from info
  std::vector<BlobRange> blobs;  // one per node, in bounds, headers checked
};

// The key fields of a cache's header (no other check), or nullopt when it has none.
std::optional<LodCacheKey> peek_lod_cache_key(std::span<const std::byte> bytes);

// The contents, or nullopt with the reason in *why (format, key mismatch, truncation, a bad
// size, range, blob header or info). Checks everything the server relies on: node ranges tile
// the points, parents come first, boxes are finite, every blob lies in the bytes with the size
// and header its point count and the layout give. A blob's payload is checked against its hash
// when it is served (check_node_blob), not here: that would read the whole file.
std::optional<LodCacheContents> decode_lod_cache(std::span<const std::byte> bytes,
                                                 const LodCacheKey& key, std::string* why);

// Whether a served blob still has the bytes it was written with.
bool check_node_blob(std::span<const std::byte> bytes, const BlobRange& blob);

// Where the cache of `file` goes: `.NAME.cloudforge-lod` beside it when that folder is writable,
// else $XDG_CACHE_HOME/cloudforge (or ~/.cache/cloudforge) under a name from its full path.
std::filesystem::path lod_cache_beside(const std::filesystem::path& file);
std::filesystem::path lod_cache_in_user_dir(const std::filesystem::path& file);

// An open, validated cache: kept mapped while a layer serves from it.
class LodCacheFile {
 public:
  LodCacheFile(std::filesystem::path path, std::shared_ptr<const void> mapping,
               std::span<const std::byte> bytes, LodCacheContents contents)
      : path_(std::move(path)),
        mapping_(std::move(mapping)),
        bytes_(bytes),
        contents_(std::move(contents)) {}
  const std::filesystem::path& path() const { return path_; }
  const LodCacheContents& contents() const { return contents_; }
  // Node `node`'s blob in the mapping. Throws IoError (and removes the cache, so the next open
  // rebuilds it) when its bytes no longer match their hash.
  std::span<const std::byte> node_blob(std::size_t node) const;

 private:
  std::filesystem::path path_;
  std::shared_ptr<const void> mapping_;
  std::span<const std::byte> bytes_;
  LodCacheContents contents_;
};

// Which cache places $CLOUDFORGE_LOD_CACHE allows: "beside" (the default: beside the file, else
// the user folder), "user" (only the user folder: for read-only or shared data) or "off" (none).
std::vector<std::filesystem::path> lod_cache_places(const std::filesystem::path& file,
                                                    std::vector<std::string>* notes);

// The size and stamp of `file` now (throws IoError when it cannot be stat'ed).
std::pair<std::uint64_t, SourceStamp> source_stamp(const std::filesystem::path& file);

// The first cache of `file` valid for it and `options` (the stamp matches, or the re-hashed
// content does), else nullptr; a cache that was there but not usable adds a note.
std::shared_ptr<const LodCacheFile> open_lod_cache(const std::filesystem::path& file,
                                                   const LodOptions& options,
                                                   std::vector<std::string>* notes);

// Writes `bytes` (from encode_lod_cache) as the cache of `file` in the first writable place
// (atomically: a temporary renamed over it) and opens it; nullptr with a note when none could be
// written. The caller takes the key's stamp before reading the source and does not cache a
// source whose stamp changed meanwhile.
std::shared_ptr<const LodCacheFile> write_lod_cache(const std::filesystem::path& file,
                                                    const std::vector<std::byte>& bytes,
                                                    std::vector<std::string>* notes);

}  // namespace cloudforge::viewer
