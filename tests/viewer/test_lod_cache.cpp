// The on-disk LOD cache: a round trip gives the same tree, and any damage, truncation or key
// mismatch is a miss (with a reason), never a tree with out-of-range ranges or indices.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/viewer/content_hash.hpp"
#include "cloudforge/viewer/lod_cache.hpp"
#include "support/test_support.hpp"

namespace cloudforge::viewer {
namespace {

namespace fs = std::filesystem;

constexpr LodOptions kOptions{.max_leaf_points = 500, .grid_resolution = 8};
constexpr std::size_t kChecksumOffset = 64;  // the header's last field

struct Fixture {
  PointCloud cloud = test::random_cloud(20000, 4, false);
  LodTree tree = build_lod_tree(cloud.points, kOptions);
  LodCacheKey key{.content_hash = 42, .file_size = 7, .cloud_size = 20000, .options = kOptions};
};

void expect_same(const LodTree& a, const LodTree& b) {
  EXPECT_EQ(a.indices, b.indices);
  EXPECT_EQ(a.point_count, b.point_count);
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    EXPECT_EQ(a.nodes[i].min, b.nodes[i].min);
    EXPECT_EQ(a.nodes[i].spacing, b.nodes[i].spacing);
    EXPECT_EQ(a.nodes[i].children, b.nodes[i].children);
    EXPECT_EQ(a.nodes[i].begin, b.nodes[i].begin);
    EXPECT_EQ(a.nodes[i].end, b.nodes[i].end);
  }
}

// Rewrites the checksum so a crafted body reaches the structure checks.
void reseal(std::vector<std::byte>& bytes) {
  const std::uint64_t sum = content_hash(std::span(bytes).subspan(72));
  std::memcpy(bytes.data() + kChecksumOffset, &sum, 8);
}

TEST(LodCache, RoundTripGivesTheSameTree) {
  const Fixture f;
  ASSERT_GT(f.tree.nodes.size(), 10u);
  std::string why;
  const auto back = decode_lod_cache(encode_lod_cache(f.tree, f.key), f.key, &why);
  ASSERT_TRUE(back) << why;
  expect_same(f.tree, *back);
}

TEST(LodCache, OtherKeyIsAMiss) {
  const Fixture f;
  const std::vector<std::byte> bytes = encode_lod_cache(f.tree, f.key);
  std::vector<LodCacheKey> others(4, f.key);
  others[0].content_hash ^= 1;
  others[1].file_size += 1;
  others[2].options.grid_resolution = 16;
  others[3].cloud_size -= 1;
  for (std::size_t i = 0; i < others.size(); ++i) {
    std::string why;
    EXPECT_FALSE(decode_lod_cache(bytes, others[i], &why)) << i;
    EXPECT_FALSE(why.empty()) << i;
  }
}

TEST(LodCache, TruncatedOrFlippedBytesAreRefused) {
  const Fixture f;
  const std::vector<std::byte> bytes = encode_lod_cache(f.tree, f.key);
  for (std::size_t cut = 0; cut < bytes.size(); cut += 97) {
    EXPECT_FALSE(decode_lod_cache(std::span(bytes).first(cut), f.key, nullptr)) << cut;
  }
  for (std::size_t at = 0; at < bytes.size(); at += 61) {
    std::vector<std::byte> damaged = bytes;
    damaged[at] ^= std::byte{0x10};
    EXPECT_FALSE(decode_lod_cache(damaged, f.key, nullptr)) << at;
  }
}

TEST(LodCache, SealedButInconsistentContentIsRefused) {
  const Fixture f;
  const std::vector<std::byte> good = encode_lod_cache(f.tree, f.key);
  const std::size_t indices_at = 72 + f.tree.nodes.size() * 56;
  auto refused = [&](std::vector<std::byte> bytes, const std::string& reason_part) {
    reseal(bytes);
    std::string why;
    EXPECT_FALSE(decode_lod_cache(bytes, f.key, &why));
    EXPECT_NE(why.find(reason_part), std::string::npos) << why;
  };
  std::vector<std::byte> bytes = good;
  const std::uint32_t too_big = 20000;
  std::memcpy(bytes.data() + indices_at, &too_big, 4);
  refused(bytes, "out of range");
  bytes = good;
  std::memcpy(bytes.data() + indices_at, bytes.data() + indices_at + 4, 4);
  refused(bytes, "two nodes");
  bytes = good;
  const std::uint32_t past_end = 0xfffffff0u;
  std::memcpy(bytes.data() + 72 + 56 + 52, &past_end, 4);  // node 1's end
  refused(bytes, "node 1");
  bytes = good;
  const std::uint32_t self = 1;
  std::memcpy(bytes.data() + 72 + 56 + 44, &self, 4);  // node 1 its own parent
  refused(bytes, "parent");
}

TEST(LodCache, SecondCallReadsTheCacheAndDamageRebuilds) {
  const test::TempDir dir;
  const Fixture f;
  const fs::path file = dir.path() / "cloud.bin";
  test::write_bytes(file.string(), std::string(reinterpret_cast<const char*>(f.cloud.points.data()),
                                               f.cloud.points.size() * 12));
  const CachedLod first = cached_lod_tree(file, f.cloud.points, kOptions);
  EXPECT_FALSE(first.from_cache);
  EXPECT_TRUE(first.notes.empty());
  ASSERT_TRUE(fs::exists(lod_cache_beside(file)));
  const CachedLod second = cached_lod_tree(file, f.cloud.points, kOptions);
  EXPECT_TRUE(second.from_cache);
  expect_same(first.tree, second.tree);

  fs::resize_file(lod_cache_beside(file), 100);  // truncated
  const CachedLod third = cached_lod_tree(file, f.cloud.points, kOptions);
  EXPECT_FALSE(third.from_cache);
  ASSERT_EQ(third.notes.size(), 1u);
  EXPECT_NE(third.notes[0].find("ignoring"), std::string::npos);
  expect_same(first.tree, third.tree);
  EXPECT_TRUE(cached_lod_tree(file, f.cloud.points, kOptions).from_cache);  // rewritten
}

TEST(LodCache, FallsBackToTheUserCacheFolder) {
  const test::TempDir dir;
  const Fixture f;
  const fs::path file = dir.path() / "cloud.bin";
  test::write_bytes(file.string(), "some bytes");
  // A folder where the cache beside the file would go: not readable as one, not replaceable.
  fs::create_directories(lod_cache_beside(file) / "x");
  const char* old = std::getenv("XDG_CACHE_HOME");
  const std::string saved = old ? old : "";
  ::setenv("XDG_CACHE_HOME", (dir.path() / "xdg").c_str(), 1);
  const CachedLod first = cached_lod_tree(file, f.cloud.points, kOptions);
  const CachedLod second = cached_lod_tree(file, f.cloud.points, kOptions);
  const fs::path user = lod_cache_in_user_dir(file);
  old ? ::setenv("XDG_CACHE_HOME", saved.c_str(), 1) : ::unsetenv("XDG_CACHE_HOME");
  EXPECT_FALSE(first.from_cache);
  EXPECT_TRUE(second.from_cache);
  EXPECT_EQ(user.parent_path(), dir.path() / "xdg" / "cloudforge");
  EXPECT_TRUE(fs::exists(user));
}

// Sets an environment variable for one scope (tests here run one at a time).
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) saved_ = old;
    ::setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() { saved_ ? ::setenv(name_, saved_->c_str(), 1) : ::unsetenv(name_); }

 private:
  const char* name_;
  std::optional<std::string> saved_;
};

TEST(LodCache, EnvironmentKeepsCachesAwayFromTheData) {
  const test::TempDir dir;
  const Fixture f;
  const fs::path file = dir.path() / "cloud.bin";
  test::write_bytes(file.string(), "shared, read-only data");
  const ScopedEnv xdg("XDG_CACHE_HOME", (dir.path() / "xdg").string());
  {
    const ScopedEnv off("CLOUDFORGE_LOD_CACHE", "off");
    EXPECT_FALSE(cached_lod_tree(file, f.cloud.points, kOptions).from_cache);
    EXPECT_FALSE(cached_lod_tree(file, f.cloud.points, kOptions).from_cache);
    EXPECT_FALSE(fs::exists(dir.path() / "xdg"));
  }
  const ScopedEnv user("CLOUDFORGE_LOD_CACHE", "user");
  EXPECT_FALSE(cached_lod_tree(file, f.cloud.points, kOptions).from_cache);
  EXPECT_TRUE(cached_lod_tree(file, f.cloud.points, kOptions).from_cache);
  EXPECT_FALSE(fs::exists(lod_cache_beside(file)));
  EXPECT_TRUE(fs::exists(lod_cache_in_user_dir(file)));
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
