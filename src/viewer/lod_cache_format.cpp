// The LOD cache file: a fixed header (magic, version, key, counts, checksum), fixed-size node
// records, then the indices; little-endian, the host's layout. Read as untrusted input.
#include <bit>
#include <cmath>
#include <cstring>

#include "cloudforge/viewer/content_hash.hpp"
#include "cloudforge/viewer/lod_cache.hpp"

namespace cloudforge::viewer {
namespace {

static_assert(std::endian::native == std::endian::little, "the cache is written little-endian");

constexpr char kMagic[8] = {'C', 'F', 'L', 'O', 'D', '\r', '\n', '\x1a'};
constexpr std::uint32_t kFormatVersion = 1;

struct Header {
  char magic[8];
  std::uint32_t version;
  std::uint32_t grid_resolution;
  std::uint64_t max_leaf_points;
  std::uint64_t content_hash;
  std::uint64_t file_size;
  std::uint64_t cloud_size;
  std::uint64_t node_count;
  std::uint64_t index_count;
  std::uint64_t checksum;  // content_hash of everything after the header
};
static_assert(sizeof(Header) == 72);

struct NodeRecord {
  double min[3];
  double size, spacing;
  std::uint32_t depth, parent, begin, end;
};
static_assert(sizeof(NodeRecord) == 56);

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
bool check_nodes(const std::vector<NodeRecord>& records, std::uint64_t index_count,
                 std::string* why) {
  std::uint32_t expected_begin = 0;
  for (std::size_t i = 0; i < records.size(); ++i) {
    const NodeRecord& r = records[i];
    const std::string at = "node " + std::to_string(i) + ": ";
    if (i == 0 ? (r.parent != LodNode::kNone || r.depth != 0)
               : (r.parent >= i || r.depth != records[r.parent].depth + 1)) {
      return fail(why, at + "parent or depth out of order");
    }
    if (i > 0 && r.depth < records[i - 1].depth) return fail(why, at + "not level by level");
    if (r.begin != expected_begin || r.end < r.begin || r.end > index_count) {
      return fail(why, at + "point range does not follow the previous one");
    }
    expected_begin = r.end;
    if (!std::isfinite(r.min[0]) || !std::isfinite(r.min[1]) || !std::isfinite(r.min[2]) ||
        !finite_non_negative(r.size) || !finite_non_negative(r.spacing)) {
      return fail(why, at + "box or spacing not finite");
    }
  }
  if (expected_begin != index_count) return fail(why, "node ranges do not cover the indices");
  return true;
}

bool check_indices(std::span<const std::uint32_t> indices, std::uint64_t cloud_size,
                   std::string* why) {
  std::vector<std::uint64_t> seen((cloud_size + 63) / 64, 0);
  for (const std::uint32_t i : indices) {
    if (i >= cloud_size) return fail(why, "point index " + std::to_string(i) + " out of range");
    std::uint64_t& word = seen[i / 64];
    const std::uint64_t bit = std::uint64_t{1} << (i % 64);
    if (word & bit) return fail(why, "point " + std::to_string(i) + " in two nodes");
    word |= bit;
  }
  return true;
}

}  // namespace

std::vector<std::byte> encode_lod_cache(const LodTree& tree, const LodCacheKey& key) {
  Header h{};
  std::memcpy(h.magic, kMagic, sizeof(kMagic));
  h.version = kFormatVersion;
  h.grid_resolution = key.options.grid_resolution;
  h.max_leaf_points = key.options.max_leaf_points;
  h.content_hash = key.content_hash;
  h.file_size = key.file_size;
  h.cloud_size = key.cloud_size;
  h.node_count = tree.nodes.size();
  h.index_count = tree.indices.size();
  const std::size_t body = tree.nodes.size() * sizeof(NodeRecord) + tree.indices.size() * 4;
  std::vector<std::byte> out(sizeof(Header) + body);
  std::byte* p = out.data() + sizeof(Header);
  for (const LodNode& n : tree.nodes) {
    const NodeRecord r{
        {n.min.x(), n.min.y(), n.min.z()}, n.size, n.spacing, n.depth, n.parent, n.begin, n.end};
    std::memcpy(p, &r, sizeof(r));
    p += sizeof(r);
  }
  if (!tree.indices.empty()) std::memcpy(p, tree.indices.data(), tree.indices.size() * 4);
  h.checksum = content_hash({out.data() + sizeof(Header), body});
  std::memcpy(out.data(), &h, sizeof(h));
  return out;
}

std::optional<LodTree> decode_lod_cache(std::span<const std::byte> bytes, const LodCacheKey& key,
                                        std::string* why) {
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
  if (h.content_hash != key.content_hash || h.file_size != key.file_size ||
      h.cloud_size != key.cloud_size) {
    return reject(why, "built from other file contents");
  }
  if (h.grid_resolution != key.options.grid_resolution ||
      h.max_leaf_points != key.options.max_leaf_points) {
    return reject(why, "built with other LOD options");
  }
  const std::size_t body = bytes.size() - sizeof(h);
  if (h.node_count > body / sizeof(NodeRecord) || h.index_count > body / 4 ||
      h.node_count * sizeof(NodeRecord) + h.index_count * 4 != body) {
    return reject(why, "truncated or padded: size does not match its counts");
  }
  if (h.index_count > key.cloud_size || (h.node_count == 0) != (h.index_count == 0) ||
      h.node_count >= LodNode::kNone) {
    return reject(why, "node or index count out of range");
  }
  if (content_hash(bytes.subspan(sizeof(h))) != h.checksum) {
    return reject(why, "checksum mismatch (damaged)");
  }
  std::vector<NodeRecord> records(h.node_count);
  const std::byte* p = bytes.data() + sizeof(h);
  if (!records.empty()) std::memcpy(records.data(), p, records.size() * sizeof(NodeRecord));
  if (!check_nodes(records, h.index_count, why)) return std::nullopt;
  LodTree tree;
  tree.indices.resize(h.index_count);
  if (!tree.indices.empty()) {
    std::memcpy(tree.indices.data(), p + records.size() * sizeof(NodeRecord),
                tree.indices.size() * 4);
  }
  if (!check_indices(tree.indices, key.cloud_size, why)) return std::nullopt;
  tree.nodes.reserve(records.size());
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
    if (i > 0) tree.nodes[r.parent].children.push_back(static_cast<std::uint32_t>(i));
    tree.nodes.push_back(std::move(n));
  }
  tree.point_count = tree.indices.size();
  return tree;
}

}  // namespace cloudforge::viewer
