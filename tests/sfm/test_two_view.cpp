#include "cloudforge/sfm/two_view.hpp"

#include <gtest/gtest.h>

#include "sfm/geom_synthetic.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

struct PairData {
  SfmCamera camera;
  SfmPose a, b;  // world to camera
  std::vector<Eigen::Vector2d> pa, pb;
  std::vector<KeypointMatch> matches;
  std::vector<char> outlier;  // per match
};

// Points seen by two cameras with 0.5 px noise, plus `outlier_fraction` random matches.
PairData make_pair(const std::vector<Eigen::Vector3d>& points, const SfmPose& a, const SfmPose& b,
                   double outlier_fraction, std::uint64_t seed) {
  PairData d;
  d.camera = test::ring_scene(1, 0, 0).camera;
  d.a = a;
  d.b = b;
  test::SceneRandom rng(seed);
  for (const Eigen::Vector3d& x : points) {
    const Eigen::Vector3d ca = a.to_camera(x), cb = b.to_camera(x);
    if (ca.z() <= 0 || cb.z() <= 0) continue;
    Eigen::Vector2d ua = camera_project(d.camera, ca), ub = camera_project(d.camera, cb);
    if (!test::in_image(d.camera, ua) || !test::in_image(d.camera, ub)) continue;
    ua += Eigen::Vector2d(rng.normal(0.5), rng.normal(0.5));
    ub += Eigen::Vector2d(rng.normal(0.5), rng.normal(0.5));
    d.pa.push_back(ua);
    d.pb.push_back(ub);
    d.matches.push_back(
        {static_cast<std::uint32_t>(d.pa.size() - 1), static_cast<std::uint32_t>(d.pb.size() - 1)});
    d.outlier.push_back(0);
  }
  const auto outliers = static_cast<std::size_t>(outlier_fraction / (1 - outlier_fraction) *
                                                 static_cast<double>(d.matches.size()));
  for (std::size_t i = 0; i < outliers; ++i) {
    d.pa.emplace_back(rng.uniform(0, 1600), rng.uniform(0, 1200));
    d.pb.emplace_back(rng.uniform(0, 1600), rng.uniform(0, 1200));
    d.matches.push_back(
        {static_cast<std::uint32_t>(d.pa.size() - 1), static_cast<std::uint32_t>(d.pb.size() - 1)});
    d.outlier.push_back(1);
  }
  return d;
}

// b relative to a.
SfmPose relative(const SfmPose& a, const SfmPose& b) {
  SfmPose r;
  r.rotation = b.rotation * a.rotation.conjugate();
  r.translation = b.translation - r.rotation * a.translation;
  return r;
}

std::vector<Eigen::Vector3d> random_points(std::size_t n, std::uint64_t seed, double depth = 0) {
  test::SceneRandom rng(seed);
  std::vector<Eigen::Vector3d> p;
  for (std::size_t i = 0; i < n; ++i) {
    p.emplace_back(rng.uniform(-2, 2), rng.uniform(-2, 2), depth == 0 ? rng.uniform(-2, 2) : depth);
  }
  return p;
}

TEST(SfmTwoView, EssentialRecoversTheRelativePose) {
  const auto scene = test::ring_scene(10, 0, 0);
  const PairData d = make_pair(random_points(600, 1), scene.poses[0], scene.poses[1], 0.2, 2);
  const TwoViewGeometry g = verify_two_view(d.camera, d.pa, d.camera, d.pb, d.matches);
  ASSERT_EQ(g.config, TwoViewConfig::Calibrated);
  ASSERT_TRUE(g.has_pose);
  const SfmPose truth = relative(d.a, d.b);
  EXPECT_LT(test::rotation_error_deg(g.relative_pose.rotation, truth.rotation), 0.1);
  EXPECT_LT(test::direction_error_deg(g.relative_pose.translation, truth.translation), 0.1);
  EXPECT_NEAR(g.relative_pose.translation.norm(), 1, 1e-12);
  // Inliers: every outlier out (up to the few that land near an epipolar line), inliers kept.
  std::size_t outliers_in = 0;
  for (const KeypointMatch& m : g.inliers) outliers_in += d.outlier[m.a];
  std::size_t true_inliers = 0;
  for (char o : d.outlier) true_inliers += o == 0;
  EXPECT_LT(outliers_in, 10u);
  EXPECT_GT(g.inliers.size() - outliers_in, 98 * true_inliers / 100);
  // The ring's neighbours are 36 degrees apart around the box: the median angle is near that.
  EXPECT_GT(g.triangulation_angle, 25);
  EXPECT_LT(g.triangulation_angle, 45);
}

TEST(SfmTwoView, DeterministicForASeed) {
  const auto scene = test::ring_scene(10, 0, 0);
  const PairData d = make_pair(random_points(400, 3), scene.poses[2], scene.poses[3], 0.3, 4);
  TwoViewOptions o;
  o.seed = 7;
  const TwoViewGeometry g1 = verify_two_view(d.camera, d.pa, d.camera, d.pb, d.matches, o);
  const TwoViewGeometry g2 = verify_two_view(d.camera, d.pa, d.camera, d.pb, d.matches, o);
  EXPECT_EQ(g1.inliers, g2.inliers);
  EXPECT_EQ(g1.relative_pose.rotation.coeffs(), g2.relative_pose.rotation.coeffs());
  EXPECT_EQ(g1.relative_pose.translation, g2.relative_pose.translation);
  EXPECT_EQ(g1.essential, g2.essential);
}

TEST(SfmTwoView, PlanarSceneWithBaselineIsPlanar) {
  // A plane z = 0 seen from two cameras 2 m apart, 8 m away.
  const SfmPose a = test::look_at({-1, -8, 0.5}, {0, 0, 0});
  const SfmPose b = test::look_at({1, -8, 0.5}, {0, 0, 0});
  std::vector<Eigen::Vector3d> plane;
  test::SceneRandom rng(5);
  for (int i = 0; i < 400; ++i) plane.emplace_back(rng.uniform(-3, 3), 0, rng.uniform(-2, 2));
  const PairData d = make_pair(plane, a, b, 0.1, 6);
  const TwoViewGeometry g = verify_two_view(d.camera, d.pa, d.camera, d.pb, d.matches);
  EXPECT_EQ(g.config, TwoViewConfig::Planar);
  EXPECT_GT(g.num_inliers_h, 300u);
  ASSERT_TRUE(g.has_pose);
  const SfmPose truth = relative(a, b);
  EXPECT_LT(test::rotation_error_deg(g.relative_pose.rotation, truth.rotation), 0.5);
  EXPECT_LT(test::direction_error_deg(g.relative_pose.translation, truth.translation), 2);
}

TEST(SfmTwoView, PureRotationIsPanoramic) {
  const SfmPose a = test::look_at({0, 0, 0}, {0, 10, 0});
  const SfmPose b = test::look_at({0, 0, 0}, {3, 10, 1});
  std::vector<Eigen::Vector3d> points;
  test::SceneRandom rng(8);
  for (int i = 0; i < 400; ++i) {
    points.emplace_back(rng.uniform(-6, 6), rng.uniform(5, 20), rng.uniform(-4, 4));
  }
  const PairData d = make_pair(points, a, b, 0.1, 9);
  const TwoViewGeometry g = verify_two_view(d.camera, d.pa, d.camera, d.pb, d.matches);
  EXPECT_EQ(g.config, TwoViewConfig::Panoramic);
  EXPECT_FALSE(g.has_pose);
  EXPECT_GT(g.num_inliers_h, 250u);
}

TEST(SfmTwoView, TooFewOrRandomMatchesAreDegenerate) {
  const auto scene = test::ring_scene(10, 0, 0);
  PairData d = make_pair(random_points(10, 1), scene.poses[0], scene.poses[1], 0, 2);
  EXPECT_EQ(verify_two_view(d.camera, d.pa, d.camera, d.pb, d.matches).config,
            TwoViewConfig::Degenerate);
  // Only random matches: no model gathers min_num_inliers... with a strict threshold.
  d = make_pair({}, scene.poses[0], scene.poses[1], 0, 2);
  test::SceneRandom rng(3);
  for (std::uint32_t i = 0; i < 60; ++i) {
    d.pa.emplace_back(rng.uniform(0, 1600), rng.uniform(0, 1200));
    d.pb.emplace_back(rng.uniform(0, 1600), rng.uniform(0, 1200));
    d.matches.push_back({i, i});
  }
  TwoViewOptions o;
  o.max_error = 1;
  o.min_num_inliers = 30;
  const TwoViewGeometry g = verify_two_view(d.camera, d.pa, d.camera, d.pb, d.matches, o);
  EXPECT_EQ(g.config, TwoViewConfig::Degenerate);
  EXPECT_TRUE(g.inliers.empty());
}

TEST(SfmTwoView, RejectsBadInput) {
  const SfmCamera c = test::ring_scene(1, 0, 0).camera;
  const std::vector<Eigen::Vector2d> p(3, Eigen::Vector2d(1, 1));
  const std::vector<KeypointMatch> bad = {{0, 5}};
  EXPECT_EQ(test::invalid_option_of([&] { verify_two_view(c, p, c, p, bad); }), "matches");
  TwoViewOptions o;
  o.confidence = 1;
  EXPECT_EQ(test::invalid_option_of([&] { verify_two_view(c, p, c, p, {}, o); }), "confidence");
  EXPECT_DOUBLE_EQ(scaled_max_error(4, 1536, 1024), 2);
}

}  // namespace
}  // namespace cloudforge
