// The on-disk LOD cache format: a round trip gives the same tree, info and node blobs, and any
// damage, truncation or key mismatch is a miss (with a reason), never out-of-range contents.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include "cloudforge/core/content_hash.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/viewer/lod_cache.hpp"
#include "support/test_support.hpp"

namespace cloudforge::viewer {
namespace {

constexpr LodOptions kOptions{.max_leaf_points = 500, .grid_resolution = 8};
constexpr std::size_t kHeaderBytes = 96;
constexpr std::size_t kChecksumOffset = 64;
constexpr std::size_t kRecordBytes = 80;

std::vector<std::uint32_t> all_points(std::size_t n) {
  std::vector<std::uint32_t> all(n);
  for (std::size_t i = 0; i < n; ++i) all[i] = static_cast<std::uint32_t>(i);
  return all;
}

struct Fixture {
  PointCloud cloud = test::random_cloud(20000, 4);
  LodTree tree = build_lod_tree(cloud.points, kOptions);
  PointLayout layout = layout_of(cloud, all_points(cloud.size()));
  LodCacheKey key{.content_hash = 42, .file_size = 7, .stamp = {1, 2, 3}, .options = kOptions};
  nlohmann::json info = {
      {"name", "c"},
      {"kind", "cloud"},
      {"format", "pcd"},
      {"encoding", "bin"},
      {"file_fields", {"x"}},
      {"points_in_file", 20000},
      {"points", 20000},
      {"triangles", 0},
      {"colors", layout.colors},
      {"normals", layout.normals},
      {"fields", nlohmann::json::array()},
      {"bbox", {{"min", {0, 0, 0}}, {"max", {1, 1, 1}}}},
      {"lod", {{"nodes", tree.nodes.size()}, {"points", 20000}, {"from_cache", false}}}};
  Fixture() {
    for (const ScalarField& field : layout.fields) {
      nlohmann::json j = {{"name", field.name}, {"min", field.min}, {"max", field.max}};
      if (field.label) {
        j["label"] = true;
        j["labels"] = field.labels;
        j["label_count"] = field.label_count;
      }
      info["fields"].push_back(j);
    }
  }
  std::vector<std::byte> encode() const {
    return encode_lod_cache(tree, key, info, layout, [&](std::size_t i, std::span<std::byte> out) {
      const LodNode& n = tree.nodes[i];
      encode_points_into(cloud, std::span(tree.indices).subspan(n.begin, n.point_count()), layout,
                         out);
    });
  }
};

// Rewrites the checksum so a crafted body reaches the structure checks.
void reseal(std::vector<std::byte>& bytes, std::size_t nodes, std::size_t info_bytes) {
  const std::uint64_t sum =
      content_hash(std::span(bytes).subspan(kHeaderBytes, nodes * kRecordBytes + info_bytes));
  std::memcpy(bytes.data() + kChecksumOffset, &sum, 8);
}

TEST(LodCache, RoundTripGivesTheTreeInfoAndBlobs) {
  const Fixture f;
  ASSERT_GT(f.tree.nodes.size(), 10u);
  ASSERT_EQ(f.layout.fields.size(), 3u);  // intensity, curvature, label
  const std::vector<std::byte> bytes = f.encode();
  std::string why;
  const auto back = decode_lod_cache(bytes, f.key, &why);
  ASSERT_TRUE(back) << why;
  EXPECT_EQ(back->tree.point_count, f.tree.point_count);
  ASSERT_EQ(back->tree.nodes.size(), f.tree.nodes.size());
  EXPECT_TRUE(back->tree.indices.empty());  // the blobs hold the points
  for (std::size_t i = 0; i < f.tree.nodes.size(); ++i) {
    const LodNode& a = f.tree.nodes[i];
    const LodNode& b = back->tree.nodes[i];
    EXPECT_EQ(a.min, b.min);
    EXPECT_EQ(a.spacing, b.spacing);
    EXPECT_EQ(a.children, b.children);
    EXPECT_EQ(a.begin, b.begin);
    EXPECT_EQ(a.end, b.end);
    const auto ids = std::span(f.tree.indices).subspan(a.begin, a.point_count());
    const std::vector<std::byte> expected = encode_points(f.cloud, ids, f.layout);
    const BlobRange& blob = back->blobs[i];
    ASSERT_TRUE(check_node_blob(bytes, blob));
    EXPECT_TRUE(std::equal(expected.begin(), expected.end(), bytes.begin() + blob.offset,
                           bytes.begin() + blob.offset + blob.size));
  }
  EXPECT_EQ(back->info, f.info);
  ASSERT_EQ(back->layout.fields.size(), f.layout.fields.size());
  EXPECT_EQ(back->layout.fields[2].labels, f.layout.fields[2].labels);
  EXPECT_TRUE(back->layout.fields[2].label);
  const auto peeked = peek_lod_cache_key(bytes);
  ASSERT_TRUE(peeked);
  EXPECT_EQ(peeked->stamp, f.key.stamp);
}

TEST(LodCache, OtherKeyIsAMiss) {
  const Fixture f;
  const std::vector<std::byte> bytes = f.encode();
  std::vector<LodCacheKey> others(3, f.key);
  others[0].content_hash ^= 1;
  others[1].file_size += 1;
  others[2].options.grid_resolution = 16;
  for (std::size_t i = 0; i < others.size(); ++i) {
    std::string why;
    EXPECT_FALSE(decode_lod_cache(bytes, others[i], &why)) << i;
    EXPECT_FALSE(why.empty()) << i;
  }
}

TEST(LodCache, TruncatedOrFlippedBytesAreRefused) {
  const Fixture f;
  const std::vector<std::byte> bytes = f.encode();
  for (std::size_t cut = 0; cut < bytes.size(); cut += 997) {
    EXPECT_FALSE(decode_lod_cache(std::span(bytes).first(cut), f.key, nullptr)) << cut;
  }
  const auto good = decode_lod_cache(bytes, f.key, nullptr);
  ASSERT_TRUE(good);
  for (std::size_t at = 0; at < bytes.size(); at += 61) {
    if (at >= 72 && at < kHeaderBytes) continue;  // the stamp: only says when to re-hash
    std::vector<std::byte> damaged = bytes;
    damaged[at] ^= std::byte{0x10};
    // Damage in a blob's payload is found when that blob is served.
    const auto back = decode_lod_cache(damaged, f.key, nullptr);
    if (!back) continue;
    std::size_t bad = 0;
    for (const BlobRange& blob : back->blobs) bad += !check_node_blob(damaged, blob);
    EXPECT_EQ(bad, 1u) << at;
  }
}

TEST(LodCache, SealedButInconsistentContentIsRefused) {
  const Fixture f;
  const std::vector<std::byte> good = f.encode();
  const std::size_t nodes = f.tree.nodes.size();
  const std::size_t info_at = kHeaderBytes + nodes * kRecordBytes;
  const std::size_t info_bytes = f.info.dump().size();
  auto refused = [&](std::vector<std::byte> bytes, const std::string& reason_part) {
    reseal(bytes, nodes, info_bytes);
    std::string why;
    EXPECT_FALSE(decode_lod_cache(bytes, f.key, &why));
    EXPECT_NE(why.find(reason_part), std::string::npos) << why;
  };
  std::vector<std::byte> bytes = good;
  const std::uint32_t past_end = 0xfffffff0u;
  std::memcpy(bytes.data() + kHeaderBytes + kRecordBytes + 52, &past_end, 4);  // node 1's end
  refused(bytes, "node 2");  // node 2 no longer follows
  bytes = good;
  const std::uint32_t self = 1;
  std::memcpy(bytes.data() + kHeaderBytes + kRecordBytes + 44, &self, 4);  // its own parent
  refused(bytes, "parent");
  bytes = good;
  const std::uint64_t shifted = 4;
  std::memcpy(bytes.data() + kHeaderBytes + kRecordBytes + 56, &shifted, 8);  // blob offset
  refused(bytes, "node 1's blob");
  bytes = good;
  bytes[info_at] = std::byte{'['};  // the info no longer an object
  refused(bytes, "layer info");
  bytes = good;
  const std::string info_text = f.info.dump();
  const std::size_t colors_at = info_text.find("\"colors\":true");
  ASSERT_NE(colors_at, std::string::npos);
  std::memcpy(bytes.data() + info_at + colors_at + 9, "1   ", 4);  // colors: 1, not a bool
  refused(bytes, "layer info");
}

TEST(LodCache, BlobHeaderMustMatchItsNode) {
  const Fixture f;
  std::vector<std::byte> bytes = f.encode();
  const auto good = decode_lod_cache(bytes, f.key, nullptr);
  ASSERT_TRUE(good);
  const std::uint32_t other_count = 3;
  std::memcpy(bytes.data() + good->blobs[2].offset + 8, &other_count, 4);
  std::string why;
  EXPECT_FALSE(decode_lod_cache(bytes, f.key, &why));
  EXPECT_NE(why.find("node 2's blob"), std::string::npos) << why;
}

TEST(ContentHash, SeesEveryBitAndIgnoresTheThreadCount) {
  std::vector<std::byte> bytes(9 << 20);  // more than two parallel blocks, a ragged tail
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = std::byte(i * 131 % 251);
  set_thread_limit(1);
  const std::uint64_t one = content_hash(bytes);
  set_thread_limit(0);
  EXPECT_EQ(one, content_hash(bytes));
  for (std::size_t at : {std::size_t{0}, std::size_t{5 << 20}, bytes.size() - 1}) {
    for (int bit = 0; bit < 8; bit += 7) {
      std::vector<std::byte> other = bytes;
      other[at] ^= std::byte(1 << bit);
      EXPECT_NE(one, content_hash(other)) << at << " bit " << bit;
    }
  }
  EXPECT_NE(content_hash(std::span(bytes).first(100)), content_hash(std::span(bytes).first(101)));
}

}  // namespace
}  // namespace cloudforge::viewer
