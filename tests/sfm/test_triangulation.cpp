#include "cloudforge/sfm/triangulation.hpp"

#include <gtest/gtest.h>

#include "sfm/geom_synthetic.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

std::vector<TriangulationView> views_of(const test::RingScene& s, const Eigen::Vector3d& x,
                                        const std::vector<std::size_t>& which, double noise,
                                        test::SceneRandom& rng) {
  std::vector<TriangulationView> v;
  for (std::size_t i : which) {
    const Eigen::Vector2d px = camera_project(s.camera, s.poses[i].to_camera(x)) +
                               Eigen::Vector2d(rng.normal(noise), rng.normal(noise));
    v.push_back({&s.camera, s.poses[i], px});
  }
  return v;
}

TEST(SfmTriangulation, ExactWithoutNoise) {
  const auto s = test::ring_scene(10, 50, 11);
  test::SceneRandom rng(1);
  for (const Eigen::Vector3d& x : s.points) {
    const auto two = views_of(s, x, {0, 1}, 0, rng);
    const TriangulatedPoint p = triangulate_point(two, {.refine = false});
    ASSERT_EQ(p.status, TriangulationStatus::Ok);
    EXPECT_LT((p.position - x).norm(), 1e-9);
    EXPECT_LT(p.max_error, 1e-6);
    const auto many = views_of(s, x, {0, 1, 2, 8, 9}, 0, rng);
    EXPECT_LT((triangulate_point(many).position - x).norm(), 1e-9);
  }
}

TEST(SfmTriangulation, NoisyMultiViewIsAccurate) {
  const auto s = test::ring_scene(10, 300, 12);
  test::SceneRandom rng(2);
  double sum_dlt = 0, sum_refined = 0, worst = 0;
  for (const Eigen::Vector3d& x : s.points) {
    const auto v = views_of(s, x, {0, 1, 2, 3}, 0.5, rng);
    const TriangulatedPoint dlt = triangulate_point(v, {.refine = false});
    const TriangulatedPoint refined = triangulate_point(v);
    ASSERT_EQ(refined.status, TriangulationStatus::Ok);
    sum_dlt += (dlt.position - x).norm();
    sum_refined += (refined.position - x).norm();
    worst = std::max(worst, (refined.position - x).norm());
  }
  // 0.5 px at f = 1200 and 8 m is about 3 mm laterally; depth is worse but bounded.
  EXPECT_LT(sum_refined / 300, 0.006);
  EXPECT_LT(worst, 0.03);
  EXPECT_LE(sum_refined, sum_dlt * 1.01);
}

TEST(SfmTriangulation, ChecksDepthAngleAndError) {
  const auto s = test::ring_scene(10, 0, 0);
  test::SceneRandom rng(3);
  // Behind: a point outside the ring, behind both cameras (which look inwards).
  const Eigen::Vector3d behind = 1.5 * (s.poses[0].centre() + s.poses[1].centre());
  ASSERT_LT(s.poses[0].to_camera(behind).z(), 0);
  const std::vector<TriangulationView> v = views_of(s, behind, {0, 1}, 0, rng);
  EXPECT_EQ(triangulate_point(v).status, TriangulationStatus::BehindCamera);
  // Small angle: two nearly coincident cameras.
  SfmPose near = s.poses[0];
  near.translation += Eigen::Vector3d(0.01, 0, 0);
  const Eigen::Vector3d x(0.3, 0.2, 0.1);
  std::vector<TriangulationView> small = {
      {&s.camera, s.poses[0], camera_project(s.camera, s.poses[0].to_camera(x))},
      {&s.camera, near, camera_project(s.camera, near.to_camera(x))}};
  const TriangulatedPoint sp = triangulate_point(small);
  EXPECT_EQ(sp.status, TriangulationStatus::SmallAngle);
  EXPECT_LT(sp.angle, 0.1);
  // Large error: three views, one pixel 20 px off.
  auto three = views_of(s, x, {0, 1, 2}, 0, rng);
  three[2].pixel.x() += 20;
  const TriangulatedPoint lp = triangulate_point(three);
  EXPECT_EQ(lp.status, TriangulationStatus::LargeError);
  EXPECT_GT(lp.max_error, 4);
  // Degenerate: one view.
  EXPECT_EQ(triangulate_point(std::span(three).first(1)).status, TriangulationStatus::Degenerate);
  EXPECT_NEAR(triangulation_angle({1, 0, 0}, {0, 1, 0}, {0, 0, 0}), 90, 1e-12);
}

}  // namespace
}  // namespace cloudforge
