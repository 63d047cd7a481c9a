// write_point_cloud_split: one file per label >= 0 of an integer field, with exactly that label's
// points; nothing left behind when a write fails.
#include <filesystem>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/io/split_write.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

PointCloud labelled(const std::vector<std::int32_t>& labels) {
  PointCloud c;
  Attribute& a = c.extra.add("cluster_id", ScalarType::Int32, 1, labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) {
    c.points.push_back({float(i), 0, 0});
    a.set(i, 0, labels[i]);
  }
  return c;
}

TEST(SplitWrite, NamesCarryTheLabelBeforeTheExtension) {
  EXPECT_EQ(split_file_name("out/objects.pcd", 3), "out/objects_3.pcd");
  EXPECT_EQ(split_file_name("a.b.ply", 12), "a.b_12.ply");
}

TEST(SplitWrite, EachLabelGetsItsOwnPointsAndNoiseIsLeftOut) {
  test::TempDir dir;
  const PointCloud c = labelled({2, -1, 0, 2, 2, 0, -1});
  const SplitWriteResult r = write_point_cloud_split(dir.file("o.pcd"), c, "cluster_id");
  EXPECT_EQ(r.labels, (std::vector<std::int64_t>{0, 2}));
  ASSERT_EQ(r.files.size(), 2u);
  EXPECT_EQ(r.files[1], dir.file("o_2.pcd"));
  const PointCloud two = read_point_cloud(r.files[1]);
  ASSERT_EQ(two.size(), 3u);
  EXPECT_EQ(two.points[0].x(), 0.f);
  EXPECT_EQ(two.points[2].x(), 4.f);
  EXPECT_EQ(read_point_cloud(r.files[0]).size(), 2u);
  EXPECT_FALSE(std::filesystem::exists(dir.file("o.pcd")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("o_-1.pcd")));
}

TEST(SplitWrite, AFieldThatIsNoIntegerLabelIsRefused) {
  test::TempDir dir;
  PointCloud c = labelled({0, 1});
  EXPECT_THROW(write_point_cloud_split(dir.file("o.pcd"), c, "segment_id"), InvalidArgument);
  c.extra.add("curvature", ScalarType::Float32, 1, 2);
  EXPECT_THROW(write_point_cloud_split(dir.file("o.pcd"), c, "curvature"), InvalidArgument);
}

TEST(SplitWrite, AFailedWriteRemovesTheFilesItWrote) {
  test::TempDir dir;
  // Label 1's target is a folder, so its write fails after label 0's file was written.
  std::filesystem::create_directory(dir.file("o_1.pcd"));
  EXPECT_THROW(write_point_cloud_split(dir.file("o.pcd"), labelled({0, 1}), "cluster_id"), Error);
  EXPECT_FALSE(std::filesystem::exists(dir.file("o_0.pcd")));
}

}  // namespace
}  // namespace cloudforge
