// A warm open: a second load of the same cloud is served from its LOD cache (node blobs and info
// byte for byte those of the cold open) without reading the file, and a changed file or a
// damaged cache is noticed and rebuilt.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <optional>

#include "cloudforge/io/io.hpp"
#include "cloudforge/viewer/layer_store.hpp"
#include "support/test_support.hpp"

namespace cloudforge::viewer {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kBudget = 1000;  // the 20000-point cloud is streamed by LOD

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

struct Scene {
  test::TempDir dir;
  fs::path file = dir.path() / "cloud.pcd";
  ScopedEnv xdg{"XDG_CACHE_HOME", (dir.path() / "xdg").string()};
  explicit Scene(std::uint32_t seed = 4) { write(seed); }
  void write(std::uint32_t seed) const {
    PointCloud cloud = test::random_cloud(20000, seed);
    cloud.points[7].x() = std::numeric_limits<float>::quiet_NaN();  // not sent
    write_point_cloud(file.string(), cloud);
  }
  std::shared_ptr<const LoadedLayer> open() const { return load_layer(file, "cloud", kBudget); }
};

std::vector<std::byte> blob_of(const std::shared_ptr<const LoadedLayer>& layer, std::size_t node) {
  const NodeBlob blob = lod_node_blob(layer, node);
  return {blob.bytes.begin(), blob.bytes.end()};
}

nlohmann::json info_without_origin(nlohmann::json info) {
  info["lod"].erase("from_cache");
  return info;
}

// Same nodes, same blobs byte for byte, same info but for from_cache.
void expect_same_page(const std::shared_ptr<const LoadedLayer>& a,
                      const std::shared_ptr<const LoadedLayer>& b) {
  ASSERT_TRUE(a->lod && b->lod);
  EXPECT_EQ(info_without_origin(a->info).dump(), info_without_origin(b->info).dump());
  EXPECT_EQ(lod_hierarchy_json(*a).dump(), lod_hierarchy_json(*b).dump());
  ASSERT_EQ(a->lod->nodes.size(), b->lod->nodes.size());
  for (std::size_t i = 0; i < a->lod->nodes.size(); ++i) {
    EXPECT_EQ(blob_of(a, i), blob_of(b, i)) << "node " << i;
  }
  ASSERT_EQ(a->layout.fields.size(), b->layout.fields.size());
  for (std::size_t i = 0; i < a->layout.fields.size(); ++i) {
    EXPECT_EQ(a->layout.fields[i].name, b->layout.fields[i].name);
    EXPECT_EQ(a->layout.fields[i].labels, b->layout.fields[i].labels);
  }
}

TEST(LodCacheOpen, WarmOpenServesTheColdPageWithoutReadingTheFile) {
  const Scene scene;
  std::shared_ptr<const LoadedLayer> uncached;
  {
    const ScopedEnv off("CLOUDFORGE_LOD_CACHE", "off");
    uncached = scene.open();  // blobs encoded from the cloud, nothing written
  }
  EXPECT_FALSE(uncached->lod_cache);
  const auto cold = scene.open();
  EXPECT_FALSE(cold->lod_from_cache);
  EXPECT_TRUE(cold->lod_cache);  // served from the cache it wrote
  EXPECT_TRUE(cold->notes.empty());
  const auto warm = scene.open();
  EXPECT_TRUE(warm->lod_from_cache);
  EXPECT_TRUE(warm->cloud.points.empty());  // the source was not read
  EXPECT_EQ(warm->info["lod"]["from_cache"], true);
  EXPECT_EQ(warm->info["points"], 19999);
  EXPECT_TRUE(warm->notes.empty());
  expect_same_page(uncached, cold);
  expect_same_page(cold, warm);
}

TEST(LodCacheOpen, ChangedContentOfTheSameSizeIsRebuilt) {
  const Scene scene;
  const auto first = scene.open();
  const auto size = fs::file_size(scene.file);
  const auto when = fs::last_write_time(scene.file);
  scene.write(5);  // other points, same header: the same size
  ASSERT_EQ(fs::file_size(scene.file), size);
  fs::last_write_time(scene.file, when + std::chrono::seconds(1));
  const auto second = scene.open();
  EXPECT_FALSE(second->lod_from_cache);
  EXPECT_NE(blob_of(first, 0), blob_of(second, 0));
  EXPECT_TRUE(scene.open()->lod_from_cache);  // the rebuilt cache is used next time
}

TEST(LodCacheOpen, TouchedButUnchangedKeepsTheCache) {
  const Scene scene;
  const auto first = scene.open();
  fs::last_write_time(scene.file, fs::last_write_time(scene.file) + std::chrono::seconds(5));
  const auto second = scene.open();  // re-hashed: the same bytes
  EXPECT_TRUE(second->lod_from_cache);
  expect_same_page(first, second);
  EXPECT_TRUE(scene.open()->lod_from_cache);  // and the stamp was refreshed
}

TEST(LodCacheOpen, TruncatedOrDamagedCacheIsRebuiltWithANote) {
  const Scene scene;
  std::shared_ptr<const LoadedLayer> uncached;
  {
    const ScopedEnv off("CLOUDFORGE_LOD_CACHE", "off");
    uncached = scene.open();
  }
  scene.open();
  const fs::path cache = lod_cache_beside(scene.file);
  ASSERT_TRUE(fs::exists(cache));
  // Cut in place (not how cloudforge writes: it renames a whole new file over the old).
  fs::resize_file(cache, fs::file_size(cache) - 100);
  const auto rebuilt = scene.open();
  EXPECT_FALSE(rebuilt->lod_from_cache);
  ASSERT_EQ(rebuilt->notes.size(), 1u);
  EXPECT_NE(rebuilt->notes[0].find("ignoring LOD cache"), std::string::npos);
  expect_same_page(uncached, rebuilt);
  // A payload byte changed: found when its node is served, and the cache is dropped.
  const std::string bytes = test::read_bytes(cache.string());
  std::string damaged = bytes;
  damaged[damaged.size() - 2] ^= 0x01;
  test::write_bytes(cache.string(), damaged);
  const auto warm = scene.open();
  ASSERT_TRUE(warm->lod_from_cache);
  const std::size_t last = warm->lod->nodes.size() - 1;
  EXPECT_THROW(lod_node_blob(warm, last), IoError);
  EXPECT_FALSE(fs::exists(cache));
  EXPECT_FALSE(scene.open()->lod_from_cache);
}

TEST(LodCacheOpen, FallsBackToTheUserCacheFolder) {
  const Scene scene;
  // A folder where the cache beside the file would go: not readable as one, not replaceable.
  fs::create_directories(lod_cache_beside(scene.file) / "x");
  EXPECT_FALSE(scene.open()->lod_from_cache);
  EXPECT_TRUE(scene.open()->lod_from_cache);
  const fs::path user = lod_cache_in_user_dir(scene.file);
  EXPECT_EQ(user.parent_path(), scene.dir.path() / "xdg" / "cloudforge");
  EXPECT_TRUE(fs::exists(user));
}

TEST(LodCacheOpen, EnvironmentKeepsCachesAwayFromTheData) {
  const Scene scene;
  {
    const ScopedEnv off("CLOUDFORGE_LOD_CACHE", "off");
    EXPECT_FALSE(scene.open()->lod_from_cache);
    EXPECT_FALSE(scene.open()->lod_from_cache);
    EXPECT_FALSE(fs::exists(scene.dir.path() / "xdg"));
  }
  const ScopedEnv user("CLOUDFORGE_LOD_CACHE", "user");
  EXPECT_FALSE(scene.open()->lod_from_cache);
  EXPECT_TRUE(scene.open()->lod_from_cache);
  EXPECT_FALSE(fs::exists(lod_cache_beside(scene.file)));
  EXPECT_TRUE(fs::exists(lod_cache_in_user_dir(scene.file)));
}

TEST(LodCacheOpen, APlyCloudWithoutFacesIsServedWarmToo) {
  const test::TempDir dir;
  const ScopedEnv xdg("XDG_CACHE_HOME", (dir.path() / "xdg").string());
  const fs::path file = dir.path() / "cloud.ply";
  write_point_cloud(file.string(), test::random_cloud(20000, 6));
  const auto cold = load_layer(file, "cloud", kBudget);
  const auto warm = load_layer(file, "cloud", kBudget);
  EXPECT_FALSE(cold->lod_from_cache);
  EXPECT_TRUE(warm->lod_from_cache);
  expect_same_page(cold, warm);
}

TEST(LodCacheOpen, ASmallerCloudThanTheBudgetIgnoresItsCache) {
  const Scene scene;
  EXPECT_TRUE(scene.open()->lod);
  const auto whole = load_layer(scene.file, "cloud", 50000);  // all points sent at once
  EXPECT_FALSE(whole->lod);
  EXPECT_FALSE(whole->points_blob.empty());
}

}  // namespace
}  // namespace cloudforge::viewer
