// The shipped tabletop walk-through (pipelines/tabletop.json: table plane, prism above it,
// Euclidean clusters, one file per object) on a synthetic table with three spheres of known
// centres standing on it, and on the real scene of objects on a table when CLOUDFORGE_DATA is set.
#include <cmath>
#include <filesystem>
#include <set>

#include <gtest/gtest.h>

#include "cli/cli_runner.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/segmentation/sample_consensus.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

namespace fs = std::filesystem;
using test::run_cli;

constexpr float kTableY = 0.2f;  // the camera looks along +z with y down: the table is below it
constexpr float kRadius = 0.04f;
const Eigen::Vector3f kCentres[] = {
    {-0.2f, kTableY - 0.06f, 0.9f}, {0.0f, kTableY - 0.06f, 1.0f}, {0.2f, kTableY - 0.06f, 0.85f}};

// A table 0.8 x 0.5 m, three spheres 2 cm above it, and a wall behind the pass-through limit.
PointCloud synthetic_table() {
  PointCloud c;
  for (int i = 0; i <= 200; ++i) {
    for (int j = 0; j <= 125; ++j)
      c.points.emplace_back(-0.4f + 0.004f * float(i), kTableY, 0.7f + 0.004f * float(j));
  }
  const int n = 3000;  // Fibonacci sphere: even coverage
  for (const Eigen::Vector3f& centre : kCentres) {
    for (int k = 0; k < n; ++k) {
      const float z = 1 - 2 * (float(k) + 0.5f) / float(n), r = std::sqrt(1 - z * z);
      const float phi = 2.399963f * float(k);
      c.points.push_back(centre +
                         kRadius * Eigen::Vector3f(r * std::cos(phi), r * std::sin(phi), z));
    }
  }
  for (int i = 0; i < 100; ++i) {
    for (int j = 0; j < 50; ++j)
      c.points.emplace_back(-0.4f + 0.008f * float(i), -0.2f + 0.008f * float(j), 2.0f);
  }
  c.set_unorganized();
  return c;
}

std::vector<fs::path> object_files(const std::string& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().rfind("object_", 0) == 0) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

test::CliResult run_tabletop(const std::string& data, const std::string& out) {
  return run_cli("run pipelines/tabletop.json --var data=" + data + " --var out=" + out + " -q",
                 "cd " + std::string(CLOUDFORGE_FIXTURES_DIR) + "/../.. && ");
}

TEST(CliTabletop, EachSphereOnTheTableIsOneObjectFile) {
  test::TempDir dir;
  fs::create_directories(dir.file("data/clouds"));
  fs::create_directory(dir.file("out"));
  write_point_cloud(dir.file("data/clouds/milk_cartoon_all_small_clorox.pcd"), synthetic_table());
  const auto r = run_tabletop(dir.file("data"), dir.file("out"));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<fs::path> files = object_files(dir.file("out"));
  ASSERT_EQ(files.size(), 3u);
  std::set<int> found;
  for (const fs::path& f : files) {
    const PointCloud o = read_point_cloud(f.string());
    EXPECT_GT(o.size(), 100u) << f;
    Eigen::Vector3f mean = Eigen::Vector3f::Zero();
    for (const auto& p : o.points) mean += p / float(o.size());
    for (int s = 0; s < 3; ++s) {
      if ((mean - kCentres[s]).norm() > 0.02f) continue;
      found.insert(s);
      // Every point of the file is on that sphere (voxel centroids sit just inside it).
      for (const auto& p : o.points)
        EXPECT_LT(std::abs((p - kCentres[s]).norm() - kRadius), 0.005f);
    }
  }
  EXPECT_EQ(found.size(), 3u) << "each sphere once";
  // The table went to its own file, the labelled objects to another.
  const PointCloud table = read_point_cloud(dir.file("out/table.ply"));
  for (const auto& p : table.points) EXPECT_NEAR(p.y(), kTableY, 0.011f);
  EXPECT_TRUE(read_point_cloud(dir.file("out/objects.pcd")).extra.contains("cluster_id"));
}

TEST(CliTabletop, TheRealSceneGivesItsThreeObjectsAboveTheTable) {
  CLOUDFORGE_REQUIRE_DATA(scene, "clouds/milk_cartoon_all_small_clorox.pcd");
  test::TempDir dir;
  const std::string data = fs::path(scene).parent_path().parent_path().string();
  const auto r = run_tabletop(data, dir.path().string());
  ASSERT_EQ(r.code, 0) << r.err;
  const SacResult table = estimate_sample_consensus(read_point_cloud(dir.file("table.ply")),
                                                    {.distance_threshold = 0.01});
  Eigen::Vector3d n(table.coefficients[0], table.coefficients[1], table.coefficients[2]);
  double d = table.coefficients[3];
  if (d < 0) n = -n, d = -d;  // the sensor (the origin) on the positive side
  std::size_t big = 0;
  for (const fs::path& f : object_files(dir.path().string())) {
    const PointCloud o = read_point_cloud(f.string());
    double top = 0;
    for (const auto& p : o.points) {
      const double h = n.dot(p.cast<double>()) + d;
      EXPECT_GE(h, 0.009) << f;  // above the table (height_min 0.01, the plane refitted)
      EXPECT_LE(h, 0.5) << f;
      top = std::max(top, h);
    }
    // The milk carton, the cartoon box and the Clorox bottle: over 1000 points, 10-30 cm tall.
    if (o.size() > 1000) {
      ++big;
      EXPECT_GT(top, 0.10) << f;
      EXPECT_LT(top, 0.30) << f;
    }
  }
  EXPECT_EQ(big, 3u);
}

}  // namespace
}  // namespace cloudforge
