// The LOD cache file (version 2): a fixed header, fixed-size node records, the layer info as
// JSON text (padded to 8 bytes), then the node blobs back to back; little-endian, the host's
// layout. Read as untrusted input.
#include <bit>
#include <cmath>
#include <cstring>

#include "cloudforge/core/content_hash.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/viewer/lod_cache.hpp"
#include "lod_cache_info.hpp"

namespace cloudforge::viewer {
namespace {

static_assert(std::endian::native == std::endian::little, "the cache is written little-endian");

constexpr char kMagic[8] = {'C', 'F', 'L', 'O', 'D', '\r', '\n', '\x1a'};
constexpr std::uint32_t kFormatVersion = 2;
constexpr std::uint64_t kMaxInfoBytes = 16u << 20;  // a few hundred fields with their labels

struct Header {
  char magic[8];
  std::uint32_t version;
  std::uint32_t grid_resolution;
  std::uint64_t max_leaf_points;
  std::uint64_t content_hash;
  std::uint64_t file_size;
  std::uint64_t node_count;
  std::uint64_t info_bytes;
  std::uint64_t blob_bytes;
  std::uint64_t checksum;  // content_hash of the node records and the info
  // The source's stamp when it was hashed: outside the checksum, so it can be refreshed.
  std::uint64_t mtime_ns, inode, device;
};
static_assert(sizeof(Header) == 96);

struct NodeRecord {
  double min[3];
  double size, spacing;
  std::uint32_t depth, parent, begin, end;
  std::uint64_t blob_offset, blob_size, blob_hash;  // offset from the first blob
};
static_assert(sizeof(NodeRecord) == 80);

std::size_t padded8(std::size_t bytes) {
  return (bytes + 7) & ~std::size_t{7};
}

bool fail(std::string* why, std::string reason) {
  if (why) *why = std::move(reason);
  return false;
}

std::nullopt_t reject(std::string* why, std::string reason) {
  if (why) *why = std::move(reason);
  return std::nullopt;
}

bool finite_non_negative(double v) {
  return std::isfinite(v) && v >= 0;
}

// Structure checks: what the server and the browser index with must be in range.
bool check_nodes(const std::vector<NodeRecord>& records, std::string* why) {
  std::uint32_t expected_begin = 0;
  for (std::size_t i = 0; i < records.size(); ++i) {
    const NodeRecord& r = records[i];
    const std::string at = "node " + std::to_string(i) + ": ";
    if (i == 0 ? (r.parent != LodNode::kNone || r.depth != 0)
               : (r.parent >= i || r.depth != records[r.parent].depth + 1)) {
      return fail(why, at + "parent or depth out of order");
    }
    if (i > 0 && r.depth < records[i - 1].depth) return fail(why, at + "not level by level");
    if (r.begin != expected_begin || r.end < r.begin) {
      return fail(why, at + "point range does not follow the previous one");
    }
    expected_begin = r.end;
    if (!std::isfinite(r.min[0]) || !std::isfinite(r.min[1]) || !std::isfinite(r.min[2]) ||
        !finite_non_negative(r.size) || !finite_non_negative(r.spacing)) {
      return fail(why, at + "box or spacing not finite");
    }
  }
  return true;
}

// Each node's blob: where the previous ended, the size its points and the layout give, and a
// point blob header that says so.
bool check_blobs(std::span<const std::byte> blobs, const std::vector<NodeRecord>& records,
                 const PointLayout& layout, std::string* why) {
  std::uint64_t expected_offset = 0;
  const std::uint32_t flags = (layout.colors ? 1u : 0u) | (layout.normals ? 2u : 0u);
  for (std::size_t i = 0; i < records.size(); ++i) {
    const NodeRecord& r = records[i];
    const std::string at = "node " + std::to_string(i) + "'s blob: ";
    const std::uint32_t count = r.end - r.begin;
    if (r.blob_offset != expected_offset || r.blob_size != point_blob_size(count, layout) ||
        r.blob_size > blobs.size() - r.blob_offset) {
      return fail(why, at + "size or place does not match its points");
    }
    std::uint32_t header[4];
    std::memcpy(header, blobs.data() + r.blob_offset, sizeof(header));
    if (header[0] != kPointBlobMagic || header[1] != kPointBlobVersion || header[2] != count ||
        header[3] != flags) {
      return fail(why, at + "header does not match its points");
    }
    expected_offset += r.blob_size;
  }
  if (expected_offset != blobs.size()) return fail(why, "node blobs do not fill their section");
  return true;
}

}  // namespace

std::vector<std::byte> encode_lod_cache(const LodTree& tree, const LodCacheKey& key,
                                        const nlohmann::json& info, const PointLayout& layout,
                                        const NodeBlobWriter& write_blob) {
  const std::string info_text = info.dump();
  std::vector<NodeRecord> records;
  records.reserve(tree.nodes.size());
  std::uint64_t blob_bytes = 0;
  for (const LodNode& n : tree.nodes) {
    const std::uint64_t size = point_blob_size(n.point_count(), layout);
    records.push_back({{n.min.x(), n.min.y(), n.min.z()},
                       n.size,
                       n.spacing,
                       n.depth,
                       n.parent,
                       n.begin,
                       n.end,
                       blob_bytes,
                       size,
                       0});
    blob_bytes += size;
  }
  const std::size_t records_bytes = records.size() * sizeof(NodeRecord);
  const std::size_t blobs_at = sizeof(Header) + records_bytes + padded8(info_text.size());
  std::vector<std::byte> out(blobs_at + blob_bytes);
  // Nodes are encoded and hashed in parallel: a cold open of a big cloud waits on this.
  parallel_for(records.size(), 1, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const std::span<std::byte> blob(out.data() + blobs_at + records[i].blob_offset,
                                      records[i].blob_size);
      write_blob(i, blob);
      records[i].blob_hash = content_hash(blob);
    }
  });
  std::byte* p = out.data() + sizeof(Header);
  if (!records.empty()) std::memcpy(p, records.data(), records_bytes);
  std::memcpy(p + records_bytes, info_text.data(), info_text.size());
  Header h{};
  std::memcpy(h.magic, kMagic, sizeof(kMagic));
  h.version = kFormatVersion;
  h.grid_resolution = key.options.grid_resolution;
  h.max_leaf_points = key.options.max_leaf_points;
  h.content_hash = key.content_hash;
  h.file_size = key.file_size;
  h.node_count = records.size();
  h.info_bytes = info_text.size();
  h.blob_bytes = blob_bytes;
  h.checksum = content_hash({p, records_bytes + info_text.size()});
  h.mtime_ns = key.stamp.mtime_ns;
  h.inode = key.stamp.inode;
  h.device = key.stamp.device;
  std::memcpy(out.data(), &h, sizeof(h));
  return out;
}

std::optional<LodCacheKey> peek_lod_cache_key(std::span<const std::byte> bytes) {
  Header h{};
  if (bytes.size() < sizeof(h)) return std::nullopt;
  std::memcpy(&h, bytes.data(), sizeof(h));
  if (std::memcmp(h.magic, kMagic, sizeof(kMagic)) != 0 || h.version != kFormatVersion) {
    return std::nullopt;
  }
  LodCacheKey key;
  key.content_hash = h.content_hash;
  key.file_size = h.file_size;
  key.stamp = {h.mtime_ns, h.inode, h.device};
  key.options.grid_resolution = h.grid_resolution;
  key.options.max_leaf_points = h.max_leaf_points;
  return key;
}

std::optional<LodCacheContents> decode_lod_cache(std::span<const std::byte> bytes,
                                                 const LodCacheKey& key, std::string* why) {
  Header h{};
  if (bytes.size() < sizeof(h)) return reject(why, "shorter than its header");
  std::memcpy(&h, bytes.data(), sizeof(h));
  if (std::memcmp(h.magic, kMagic, sizeof(kMagic)) != 0) {
    return reject(why, "not a cloudforge LOD cache");
  }
  if (h.version != kFormatVersion) {
    return reject(why, "format version " + std::to_string(h.version) + ", this build reads " +
                           std::to_string(kFormatVersion));
  }
  if (h.content_hash != key.content_hash || h.file_size != key.file_size) {
    return reject(why, "built from other file contents");
  }
  if (h.grid_resolution != key.options.grid_resolution ||
      h.max_leaf_points != key.options.max_leaf_points) {
    return reject(why, "built with other LOD options");
  }
  const std::size_t body = bytes.size() - sizeof(h);
  if (h.node_count >= LodNode::kNone || h.info_bytes > kMaxInfoBytes ||
      h.node_count * sizeof(NodeRecord) + padded8(h.info_bytes) > body ||
      h.blob_bytes != body - h.node_count * sizeof(NodeRecord) - padded8(h.info_bytes)) {
    return reject(why, "truncated or padded: size does not match its counts");
  }
  const std::byte* p = bytes.data() + sizeof(h);
  const std::size_t records_bytes = h.node_count * sizeof(NodeRecord);
  if (content_hash({p, records_bytes + h.info_bytes}) != h.checksum) {
    return reject(why, "checksum mismatch (damaged)");
  }
  std::vector<NodeRecord> records(h.node_count);
  if (!records.empty()) std::memcpy(records.data(), p, records_bytes);
  if (!check_nodes(records, why)) return std::nullopt;
  LodCacheContents out;
  out.tree.point_count = records.empty() ? 0 : records.back().end;
  const std::string_view info_text(reinterpret_cast<const char*>(p + records_bytes), h.info_bytes);
  auto info = read_layer_info(info_text, out.tree.point_count, records.size(), why);
  if (!info) return std::nullopt;
  out.info = std::move(info->first);
  out.layout = std::move(info->second);
  const std::size_t blobs_at = sizeof(h) + records_bytes + padded8(h.info_bytes);
  for (std::size_t at = sizeof(h) + records_bytes + h.info_bytes; at < blobs_at; ++at) {
    if (bytes[at] != std::byte{0}) return reject(why, "padding after the info not zero");
  }
  if (!check_blobs(bytes.subspan(blobs_at), records, out.layout, why)) return std::nullopt;
  out.tree.nodes.reserve(records.size());
  out.blobs.reserve(records.size());
  for (std::size_t i = 0; i < records.size(); ++i) {
    const NodeRecord& r = records[i];
    LodNode n;
    n.min = {r.min[0], r.min[1], r.min[2]};
    n.size = r.size;
    n.spacing = r.spacing;
    n.depth = r.depth;
    n.parent = r.parent;
    n.begin = r.begin;
    n.end = r.end;
    if (i > 0) out.tree.nodes[r.parent].children.push_back(static_cast<std::uint32_t>(i));
    out.tree.nodes.push_back(std::move(n));
    out.blobs.push_back({blobs_at + r.blob_offset, r.blob_size, r.blob_hash});
  }
  return out;
}

bool check_node_blob(std::span<const std::byte> bytes, const BlobRange& blob) {
  return blob.offset <= bytes.size() && blob.size <= bytes.size() - blob.offset &&
         content_hash(bytes.subspan(blob.offset, blob.size)) == blob.hash;
}

}  // namespace cloudforge::viewer
