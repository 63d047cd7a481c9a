// `cloudforge segment METHOD IN OUT` as a user runs it: a table plane removed by sample
// consensus, then the object on it as one Euclidean cluster; --split writes a file per segment.
#include <cstring>
#include <filesystem>

#include <gtest/gtest.h>

#include "cli/cli_runner.hpp"
#include "cloudforge/io/io.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

using test::run_cli;

// A 1.2 m square table of 3600 points and an 8 x 8 x 8 block 0.3 m above it.
PointCloud table_and_block() {
  PointCloud c;
  for (int i = 0; i < 60; ++i) {
    for (int j = 0; j < 60; ++j) c.points.emplace_back(0.02f * float(i), 0.02f * float(j), 0.0f);
  }
  for (int i = 0; i < 8; ++i) {  // a 8 x 8 x 8 block of points 0.3 m above the table
    for (int j = 0; j < 8; ++j) {
      for (int k = 0; k < 8; ++k) {
        c.points.emplace_back(0.5f + 0.01f * float(i), 0.5f + 0.01f * float(j),
                              0.3f + 0.01f * float(k));
      }
    }
  }
  c.set_unorganized();
  return c;
}

TEST(CliSegment, ThePlaneGoesAndTheObjectIsOneCluster) {
  test::TempDir dir;
  const PointCloud c = table_and_block();
  write_point_cloud(dir.file("scene.ply"), c);
  auto r = run_cli("segment sac " + dir.file("scene.ply") + " " + dir.file("objects.ply") +
                   " --distance-threshold 0.005 --output outliers");
  ASSERT_EQ(r.code, 0) << r.err;
  const PointCloud objects = read_point_cloud(dir.file("objects.ply"));
  EXPECT_EQ(objects.size(), 512u);
  r = run_cli("segment euclidean_clusters " + dir.file("objects.ply") + " " +
              dir.file("clusters.ply") + " --tolerance 0.015");
  ASSERT_EQ(r.code, 0) << r.err;
  const PointCloud clusters = read_point_cloud(dir.file("clusters.ply"));
  const Attribute* id = clusters.extra.find("cluster_id");
  ASSERT_NE(id, nullptr);
  std::vector<std::int32_t> labels(clusters.size());
  std::memcpy(labels.data(), id->bytes.data(), id->bytes.size());
  for (std::int32_t l : labels) EXPECT_EQ(l, 0);
  // --split: the plane (segment 0) to its own file; a missing folder is refused before the run.
  r = run_cli("segment sac " + dir.file("scene.ply") + " " + dir.file("l.ply") +
              " --distance-threshold 0.005 --split " + dir.file("nowhere"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("no such folder"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("l.ply")));
  std::filesystem::create_directory(dir.file("parts"));
  r = run_cli("segment sac " + dir.file("scene.ply") + " " + dir.file("l.ply") +
              " --distance-threshold 0.005 --max-models 2 --min-inliers 50 --split " +
              dir.file("parts"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_point_cloud(dir.file("parts/l_0.ply")).size(), 3600u);           // the table
  const std::size_t second = read_point_cloud(dir.file("parts/l_1.ply")).size();  // in the block
  EXPECT_GE(second, 64u);
  EXPECT_LE(second, 512u);
  // Two-input stages take their second cloud as an option named after its port.
  r = run_cli("segment sac " + dir.file("scene.ply") + " " + dir.file("table.ply") +
              " --distance-threshold 0.005 --output inliers");
  ASSERT_EQ(r.code, 0) << r.err;
  r = run_cli("segment polygonal_prism " + dir.file("scene.ply") + " " + dir.file("above.ply") +
              " --base " + dir.file("table.ply") + " --height-min 0.01");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_point_cloud(dir.file("above.ply")).size(), 512u);  // the block, not the table
  r = run_cli("segment segment-differences " + dir.file("scene.ply") + " " + dir.file("new.ply") +
              " --reference " + dir.file("table.ply") + " --distance 0.01");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_point_cloud(dir.file("new.ply")).size(), 512u);
  r = run_cli("segment polygonal_prism " + dir.file("scene.ply") + " " + dir.file("x.ply"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("cloudforge: error: --base is required"), std::string::npos) << r.err;
  r = run_cli("segment segment_differences " + dir.file("scene.ply") + " " + dir.file("table.ply") +
              " --reference " + dir.file("table.ply"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("is also the --reference file"), std::string::npos) << r.err;
  r = run_cli("segment dbscan " + dir.file("objects.ply") + " " + dir.file("d.ply") + " --eps 0");
  EXPECT_EQ(r.code, 2);  // out of range: a usage error naming the option
  EXPECT_NE(r.err.find("--eps"), std::string::npos) << r.err;
}

TEST(CliSegment, SplitWorksForAnyOutputFormatAndFailsBeforeTheWork) {
  test::TempDir dir;
  write_point_cloud(dir.file("scene.ply"), table_and_block());
  std::filesystem::create_directory(dir.file("parts"));
  // An XYZ output stores no int32 labels: the parts come from the labels in memory.
  auto r = run_cli("segment euclidean_clusters " + dir.file("scene.ply") + " " + dir.file("l.xyz") +
                   " --tolerance 0.025 --split " + dir.file("parts"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_point_cloud(dir.file("parts/l_0.xyz")).size(), 3600u);
  EXPECT_EQ(read_point_cloud(dir.file("parts/l_1.xyz")).size(), 512u);
  // Fewer clusters on a re-run: the earlier part is reported, not deleted.
  r = run_cli("segment euclidean_clusters " + dir.file("scene.ply") + " " + dir.file("l.xyz") +
              " --tolerance 0.025 --min-cluster-size 1000 --split " + dir.file("parts"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("1 files from an earlier split remain"), std::string::npos) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir.file("parts/l_1.xyz")));
  // A selection of points has no labels to split by: a usage error before anything is written.
  r = run_cli("segment sac " + dir.file("scene.ply") + " " + dir.file("in.ply") +
              " --distance-threshold 0.005 --output inliers --split " + dir.file("parts"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--output label"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("in.ply")));
  // A part that cannot be written fails the run before OUT is written.
  std::filesystem::create_directory(dir.file("parts/m_1.ply"));
  r = run_cli("segment euclidean_clusters " + dir.file("scene.ply") + " " + dir.file("m.ply") +
              " --tolerance 0.025 --split " + dir.file("parts"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("is a directory"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("m.ply")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("parts/m_0.ply")));
}

}  // namespace
}  // namespace cloudforge
