#include "cloudforge/sfm/absolute_pose.hpp"

#include <gtest/gtest.h>

#include "sfm/geom_synthetic.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

struct PnpData {
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> points;
  std::vector<char> outlier;
};

PnpData make_pnp(const test::RingScene& s, const SfmPose& pose, double outlier_fraction,
                 std::uint64_t seed) {
  PnpData d;
  test::SceneRandom rng(seed);
  for (const Eigen::Vector3d& x : s.points) {
    const Eigen::Vector2d px = camera_project(s.camera, pose.to_camera(x));
    if (!test::in_image(s.camera, px)) continue;
    d.points.push_back(x);
    if (rng.uniform(0, 1) < outlier_fraction) {
      d.pixels.emplace_back(rng.uniform(0, 1600), rng.uniform(0, 1200));
      d.outlier.push_back(1);
    } else {
      d.pixels.push_back(px + Eigen::Vector2d(rng.normal(0.5), rng.normal(0.5)));
      d.outlier.push_back(0);
    }
  }
  return d;
}

TEST(SfmAbsolutePose, RecoversThePoseWithOutliers) {
  const auto s = test::ring_scene(10, 400, 21);
  for (std::size_t cam = 0; cam < 10; cam += 3) {
    const PnpData d = make_pnp(s, s.poses[cam], 0.2, 100 + cam);
    const AbsolutePoseResult r = estimate_absolute_pose(s.camera, d.pixels, d.points);
    ASSERT_TRUE(r.success);
    EXPECT_LT(test::rotation_error_deg(r.pose.rotation, s.poses[cam].rotation), 0.1);
    EXPECT_LT((r.pose.centre() - s.poses[cam].centre()).norm(), 0.02);  // 8 m away
    std::size_t outliers_in = 0, true_inliers = 0;
    for (std::uint32_t i : r.inliers) outliers_in += d.outlier[i];
    for (char o : d.outlier) true_inliers += o == 0;
    EXPECT_LE(outliers_in, 2u);
    EXPECT_GE(r.inliers.size() - outliers_in, 98 * true_inliers / 100);
    EXPECT_LT(r.rms_error, 1.0);
    EXPECT_TRUE(std::is_sorted(r.inliers.begin(), r.inliers.end()));
  }
}

TEST(SfmAbsolutePose, DeterministicForASeed) {
  const auto s = test::ring_scene(10, 300, 22);
  const PnpData d = make_pnp(s, s.poses[4], 0.4, 5);
  AbsolutePoseOptions o;
  o.seed = 3;
  const AbsolutePoseResult a = estimate_absolute_pose(s.camera, d.pixels, d.points, o);
  const AbsolutePoseResult b = estimate_absolute_pose(s.camera, d.pixels, d.points, o);
  ASSERT_TRUE(a.success);
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_EQ(a.pose.rotation.coeffs(), b.pose.rotation.coeffs());
  EXPECT_EQ(a.pose.translation, b.pose.translation);
}

TEST(SfmAbsolutePose, FailsCleanly) {
  const auto s = test::ring_scene(10, 300, 23);
  PnpData d = make_pnp(s, s.poses[0], 1.0, 6);  // all outliers
  EXPECT_FALSE(estimate_absolute_pose(s.camera, d.pixels, d.points).success);
  d.pixels.resize(3);
  d.points.resize(3);
  EXPECT_FALSE(estimate_absolute_pose(s.camera, d.pixels, d.points).success);
  d.points.resize(2);
  EXPECT_EQ(test::invalid_option_of([&] { estimate_absolute_pose(s.camera, d.pixels, d.points); }),
            "points");
}

}  // namespace
}  // namespace cloudforge
