// Fusing scans by voxel: the same surface seen by two scans at known poses becomes one point per
// voxel with averaged attributes and the index of the scan that gave most of its points.
#include <cmath>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/registration/fuse.hpp"

namespace cloudforge {
namespace {

constexpr float kVoxel = 0.1f;

Eigen::Isometry3d pose(double degrees, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = Eigen::AngleAxisd(degrees * M_PI / 180, axis.normalized()).matrix();
  p.translation() = t;
  return p;
}

// World points at the centres of a 10 x 10 x 2 block of voxels.
std::vector<Eigen::Vector3f> world_points() {
  std::vector<Eigen::Vector3f> w;
  for (float i = 0; i < 10; ++i) {
    for (float j = 0; j < 10; ++j) {
      for (float k = 0; k < 2; ++k)
        w.push_back(kVoxel * Eigen::Vector3f(i + 0.5f, j - 4.5f, k + 2.5f));
    }
  }
  return w;
}

// The world points in the frame of a scan at `p`, with world normal `n`, colour and intensity.
PointCloud scan_at(const Eigen::Isometry3d& p, const Eigen::Vector3d& n, Rgb8 color,
                   float intensity) {
  PointCloud c;
  for (const auto& w : world_points()) {
    c.points.push_back((p.inverse() * w.cast<double>()).cast<float>());
    c.normals.push_back((p.linear().transpose() * n).cast<float>());
    c.colors.push_back(color);
    c.intensity.push_back(intensity);
  }
  return c;
}

struct Pair {
  std::vector<PointCloud> scans;
  std::vector<Eigen::Isometry3d> poses;
};

Pair two_scans() {
  Pair p;
  p.poses = {pose(30, {0, 0, 1}, {1, 2, 0}), pose(-50, {1, 1, 0}, {-2, 0.5, 1})};
  p.scans = {scan_at(p.poses[0], {0, 0, 1}, {10, 20, 30}, 1.0f),
             scan_at(p.poses[1], {1, 0, 0}, {30, 40, 51}, 2.0f)};
  return p;
}

TEST(Fuse, TwoScansOfOneSurfaceGiveOnePointPerVoxel) {
  const Pair p = two_scans();
  const PointCloud fused = fuse_scans(p.scans, p.poses, {.voxel_size = kVoxel});
  const std::vector<Eigen::Vector3f> world = world_points();
  ASSERT_EQ(fused.size(), world.size());
  const Attribute* scan = fused.extra.find("scan");
  ASSERT_NE(scan, nullptr);
  EXPECT_EQ(scan->type, ScalarType::UInt32);
  const Eigen::Vector3f normal = Eigen::Vector3f(1, 0, 1).normalized();
  for (std::size_t i = 0; i < fused.size(); ++i) {
    // Ascending voxel order is x, then y, then z: the order world_points() lists them in.
    EXPECT_LT((fused.points[i] - world[i]).norm(), 1e-5f) << i;
    EXPECT_LT((fused.normals[i] - normal).norm(), 1e-5f) << i;
    EXPECT_EQ(fused.colors[i], (Rgb8{20, 30, 41})) << i;  // 40.5 rounds up
    EXPECT_FLOAT_EQ(fused.intensity[i], 1.5f);
    EXPECT_EQ(scan->get(i), 0) << i;  // one point each: the tie goes to the lower index
  }
}

TEST(Fuse, TheScanWithMostPointsInAVoxelNamesIt) {
  Pair p = two_scans();
  // Scan 1 sees the first voxel twice: it is scan 1's voxel, and its mean moves.
  const Eigen::Vector3d extra_world =
      world_points()[0].cast<double>() + Eigen::Vector3d(0.03, 0, 0);
  p.scans[1].points.push_back((p.poses[1].inverse() * extra_world).cast<float>());
  p.scans[1].normals.push_back(p.scans[1].normals[0]);
  p.scans[1].colors.push_back(p.scans[1].colors[0]);
  p.scans[1].intensity.push_back(5.0f);
  const PointCloud fused = fuse_scans(p.scans, p.poses, {.voxel_size = kVoxel});
  ASSERT_EQ(fused.size(), world_points().size());
  EXPECT_EQ(fused.extra.find("scan")->get(0), 1);
  EXPECT_EQ(fused.extra.find("scan")->get(1), 0);
  EXPECT_NEAR(fused.points[0].x(), world_points()[0].x() + 0.01f, 1e-5f);
  EXPECT_FLOAT_EQ(fused.intensity[0], (1.0f + 2.0f + 5.0f) / 3);
}

TEST(Fuse, OnlyArraysEveryScanHasAreKept) {
  Pair p = two_scans();
  p.scans[1].colors.clear();
  p.scans[0].points[3] = Eigen::Vector3f::Constant(NAN);  // skipped
  const PointCloud fused = fuse_scans(p.scans, p.poses, {.voxel_size = kVoxel});
  EXPECT_FALSE(fused.has_colors());
  EXPECT_TRUE(fused.has_normals());
  EXPECT_EQ(fused.size(), world_points().size());
  EXPECT_EQ(fused.extra.find("scan")->get(3), 1);  // only scan 1 saw voxel 3 now
}

TEST(Fuse, BadInputIsRefused) {
  const Pair p = two_scans();
  EXPECT_THROW(fuse_scans(p.scans, std::span(p.poses).first(1)), InvalidArgument);
  std::vector<Eigen::Isometry3d> scaled = p.poses;
  scaled[1].linear() *= 2;
  EXPECT_THROW(fuse_scans(p.scans, scaled), InvalidArgument);
  EXPECT_THROW(fuse_scans(p.scans, p.poses, {.voxel_size = 0}), InvalidArgument);
}

TEST(Fuse, SameBitsWhateverTheThreadCount) {
  std::vector<PointCloud> scans;
  std::vector<Eigen::Isometry3d> poses;
  for (int s = 0; s < 3; ++s) {
    poses.push_back(pose(20.0 * s, {0, 1, 1}, {0.1 * s, 0, 0}));
    PointCloud c = scan_at(poses.back(), {0, 0, 1}, {1, 2, 3}, 1.0f);
    for (int r = 0; r < 40; ++r) {  // denser, so voxels hold many points
      PointCloud copy = scan_at(pose(20.0 * s + 0.3 * r, {0, 1, 1}, {0.1 * s, 0, 0.001 * r}),
                                {0, 0, 1}, {1, 2, 3}, static_cast<float>(r));
      c.points.insert(c.points.end(), copy.points.begin(), copy.points.end());
      c.normals.insert(c.normals.end(), copy.normals.begin(), copy.normals.end());
      c.colors.insert(c.colors.end(), copy.colors.begin(), copy.colors.end());
      c.intensity.insert(c.intensity.end(), copy.intensity.begin(), copy.intensity.end());
    }
    scans.push_back(std::move(c));
  }
  set_thread_limit(1);
  const PointCloud one = fuse_scans(scans, poses, {.voxel_size = 0.02f});
  set_thread_limit(4);
  const PointCloud four = fuse_scans(scans, poses, {.voxel_size = 0.02f});
  set_thread_limit(0);
  EXPECT_GT(one.size(), 1000u);
  EXPECT_EQ(one.points, four.points);
  EXPECT_EQ(one.normals, four.normals);
  EXPECT_EQ(one.intensity, four.intensity);
  EXPECT_EQ(one.extra, four.extra);
}

}  // namespace
}  // namespace cloudforge
