// The ICP family against known motions: every metric on two different samplings of one surface,
// coloured ICP where geometry alone cannot decide, unconstrained directions reported, robust
// kernels against outliers, the pyramid from far, and one clear error for each bad input.
#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/features/normals.hpp"
#include "cloudforge/registration/icp.hpp"
#include "registration/global_cases.hpp"
#include "support/shapes.hpp"

namespace cloudforge {
namespace {

using test::rotation_error_deg;
const auto pose = test::rigid;

double translation_error(const SimilarityTransform& a, const SimilarityTransform& b) {
  return (a.translation - b.translation).norm();
}

// Colours that vary smoothly over the surface, for coloured ICP.
void paint(PointCloud& c) {
  c.colors.clear();
  for (const auto& p : c.points) {
    const auto v = static_cast<std::uint8_t>(127.5 + 127 * std::sin(6 * p.x() + 4 * p.y()));
    c.colors.push_back({v, v, v});
  }
}

PointCloud with_normals(PointCloud c) {
  add_normals(c, {.neighborhood = Neighborhood::knn(15),
                  .viewpoint = Eigen::Vector3f(0, 0, 0)});  // inward on a closed surface
  return c;
}

// Two different samplings of the bumpy sphere; `truth` maps the source onto the target.
struct Case {
  PointCloud source, target;
  SimilarityTransform truth;
};

Case bumpy_case(double degrees, Eigen::Vector3d shift = {0.05, -0.02, 0.03}) {
  Case c;
  c.target = test::bumpy_sphere(4000, 7);
  paint(c.target);
  c.target = with_normals(c.target);
  c.source = test::bumpy_sphere(4000, 8);
  paint(c.source);
  c.source = with_normals(c.source);
  c.truth = pose(degrees, {1, 2, -1}, shift);
  transform_in_place(c.source, c.truth.inverse());
  return c;
}

class EveryMetric : public testing::TestWithParam<IcpMetric> {};

TEST_P(EveryMetric, RecoversAKnownMotionBetweenTwoSamplings) {
  const Case c = bumpy_case(12);
  // Point-to-point creeps along a near-sphere (the reason for the other metrics): more steps.
  const bool plane_like = GetParam() != IcpMetric::PointToPoint;
  const IcpResult r = estimate_icp(c.source, c.target,
                                   {.metric = GetParam(),
                                    .max_correspondence_distance = 0.3,
                                    .max_iterations = plane_like ? 50u : 400u});
  EXPECT_TRUE(r.converged);
  // Two samplings ~0.06 apart: point-to-point pays for pairing a point with a neighbour.
  // Point-to-point cannot do better than the samplings' spacing allows on a near-sphere.
  EXPECT_LT(rotation_error_deg(r.transform, c.truth), plane_like ? 0.3 : 5.0);
  EXPECT_LT(translation_error(r.transform, c.truth), plane_like ? 0.003 : 0.03);
  EXPECT_GT(r.fitness, 0.99);
  EXPECT_TRUE(r.unconstrained.empty());
}

TEST_P(EveryMetric, SameBitsWhateverTheThreadCount) {
  const Case c = bumpy_case(10);
  const IcpOptions o{
      .metric = GetParam(), .max_correspondence_distance = 0.3, .kernel = RobustKernel::Tukey};
  set_thread_limit(1);
  const IcpResult one = estimate_icp(c.source, c.target, o);
  set_thread_limit(0);
  const IcpResult all = estimate_icp(c.source, c.target, o);
  EXPECT_EQ(one.transform.matrix(), all.transform.matrix());
  EXPECT_EQ(one.iterations, all.iterations);
  EXPECT_EQ(one.information, all.information);
}

INSTANTIATE_TEST_SUITE_P(Icp, EveryMetric,
                         testing::Values(IcpMetric::PointToPoint, IcpMetric::PointToPlane,
                                         IcpMetric::Symmetric, IcpMetric::Generalized,
                                         IcpMetric::Colored),
                         [](const auto& metric) {
                           return std::string(name_of<IcpMetric>(kIcpMetricNames, metric.param));
                         });

// A flat patch with a texture: only the colours fix where it lies within the plane.
PointCloud textured_plane(float offset) {
  PointCloud c = test::plane_grid({offset, 0, 0}, {1, 0, 0}, {0, 1, 0}, 80, 80, 0.0125f, 0.0125f,
                                  Eigen::Vector3f(0, 0, 1));
  for (auto& p : c.points) p.x() -= offset;  // the grid stays put; the texture moves
  c.colors.clear();
  for (const auto& p : c.points) {
    const float x = p.x() + offset;
    const auto v = static_cast<std::uint8_t>(127.5 + 120 * std::sin(9 * x) * std::cos(7 * p.y()));
    c.colors.push_back({v, v, v});
  }
  return c;
}

TEST(IcpMetrics, ColouredIcpFindsAShiftWithinAPlaneThatGeometryCannotSee) {
  const PointCloud target = textured_plane(0);
  const PointCloud source = textured_plane(0.03f);  // its texture 3 cm further along x
  const IcpResult plane = estimate_icp(
      source, target, {.metric = IcpMetric::PointToPlane, .max_correspondence_distance = 0.1});
  EXPECT_EQ(plane.unconstrained.size(), 3u);                   // x, y and the rotation about z
  EXPECT_LT(std::abs(plane.transform.translation.x()), 1e-6);  // never moved along them
  const IcpResult coloured = estimate_icp(source, target,
                                          {.metric = IcpMetric::Colored,
                                           .max_correspondence_distance = 0.1,
                                           .photometric_weight = 0.5});
  EXPECT_NEAR(coloured.transform.translation.x(), 0.03, 0.003);
  EXPECT_NEAR(coloured.transform.translation.y(), 0, 0.003);
}

TEST(IcpMetrics, APlaneOnAPlaneReportsWhatItCannotFix) {
  PointCloud target = test::plane_grid({-1, -1, 0}, {1, 0, 0}, {0, 1, 0}, 60, 60, 1 / 30.0f,
                                       1 / 30.0f, Eigen::Vector3f(0, 0, 1));
  PointCloud source = target;
  transform_in_place(source, pose(0, {0, 0, 1}, {0, 0, 0.02}));
  const IcpResult r = estimate_icp(
      source, target, {.metric = IcpMetric::PointToPlane, .max_correspondence_distance = 0.2});
  ASSERT_EQ(r.unconstrained.size(), 3u);
  // The free directions span tx, ty and rz: together they have no share in rx, ry, tz.
  for (const Vector6d& d : r.unconstrained) {
    EXPECT_NEAR(d[0], 0, 1e-6);
    EXPECT_NEAR(d[1], 0, 1e-6);
    EXPECT_NEAR(d[5], 0, 1e-6);
  }
  EXPECT_NEAR(r.transform.translation.z(), -0.02, 1e-6);  // what it can fix, it fixes
}

// Redescending kernels give clutter no pull at all; Huber and Cauchy only bound it, which on a
// near-sphere (rotations barely constrained) is not enough, so they are not asked to here.
TEST(IcpMetrics, ARedescendingKernelIgnoresOutliersThatPlainIcpFollows) {
  Case c = bumpy_case(8);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-0.4f, 0.4f);
  for (int i = 0; i < 1500; ++i) {  // a slab of clutter just outside the surface
    c.source.points.emplace_back(u(rng), u(rng), 1.15f + u(rng) / 4);
    c.source.normals.emplace_back(0, 0, -1);
    c.source.colors.push_back({0, 0, 0});
  }
  c.source.set_unorganized();
  for (RobustKernel k : {RobustKernel::Tukey, RobustKernel::GemanMcClure}) {
    const IcpResult r = estimate_icp(
        c.source, c.target,
        {.metric = IcpMetric::PointToPlane, .max_correspondence_distance = 0.3, .kernel = k});
    EXPECT_LT(rotation_error_deg(r.transform, c.truth), 0.5)
        << name_of<RobustKernel>(kRobustKernelNames, k);
  }
  const IcpResult plain = estimate_icp(
      c.source, c.target, {.metric = IcpMetric::PointToPlane, .max_correspondence_distance = 0.3});
  EXPECT_GT(rotation_error_deg(plain.transform, c.truth), 1.0);
}

// (Where the pyramid's reach matters, partial scans of the bunny: test_icp_scans.cpp.)
TEST(IcpMetrics, ThePyramidEndsAtTheFinestLevelsAccuracy) {
  const Case c = bumpy_case(40, {0.3, 0.15, 0});
  IcpOptions o{.metric = IcpMetric::PointToPlane, .kernel = RobustKernel::Tukey};
  o.pyramid = multiscale_levels(0.04);
  const IcpResult r = estimate_icp(c.source, c.target, o);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(rotation_error_deg(r.transform, c.truth), 0.3);
  EXPECT_LT(translation_error(r.transform, c.truth), 0.003);
  EXPECT_GT(r.iterations, 3u);
  EXPECT_GT(r.fitness, 0.99);  // scored on the full clouds at the finest distance, 0.08
}

TEST(IcpMetrics, BadInputIsOneClearError) {
  const Case c = bumpy_case(5);
  PointCloud bare = c.source;
  bare.normals.clear();
  try {
    estimate_icp(c.source, bare, {.metric = IcpMetric::PointToPlane});
    ADD_FAILURE() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("features.normals"), std::string::npos) << e.what();
  }
  EXPECT_THROW(estimate_icp(bare, c.target, {.metric = IcpMetric::Symmetric}), InvalidArgument);
  PointCloud grey = c.source;
  grey.colors.clear();
  EXPECT_THROW(estimate_icp(grey, c.target, {.metric = IcpMetric::Colored}), InvalidArgument);
  EXPECT_THROW(
      estimate_icp(c.source, c.target, {.metric = IcpMetric::PointToPlane, .with_scale = true}),
      InvalidArgument);
  SimilarityTransform sheared;
  sheared.rotation(0, 1) = 0.1;
  EXPECT_THROW(estimate_icp(c.source, c.target, {.initial = sheared}), InvalidArgument);
  SimilarityTransform scaled;
  scaled.scale = 2;
  EXPECT_THROW(estimate_icp(c.source, c.target, {.initial = scaled}), InvalidArgument);
  EXPECT_THROW(estimate_icp(c.source, c.target, {.max_normal_angle_deg = 0}), InvalidArgument);
  EXPECT_THROW(estimate_icp(c.source, c.target, {.pyramid = {{0.1, -1, 10}}}), InvalidArgument);
  PointCloud nan_normals = c.target;
  for (auto& n : nan_normals.normals) n.x() = NAN;
  EXPECT_THROW(estimate_icp(c.source, nan_normals, {.metric = IcpMetric::PointToPlane}),
               InvalidArgument);
}

TEST(IcpMetrics, ReciprocalAndNormalAngleRejectionKeepFewerPairsNotWorseResults) {
  const Case c = bumpy_case(6);
  const IcpResult r = estimate_icp(c.source, c.target,
                                   {.metric = IcpMetric::PointToPlane,
                                    .max_correspondence_distance = 0.3,
                                    .reciprocal = true,
                                    .max_normal_angle_deg = 30});
  EXPECT_LT(rotation_error_deg(r.transform, c.truth), 0.3);
  EXPECT_TRUE(r.converged);
}

}  // namespace
}  // namespace cloudforge
