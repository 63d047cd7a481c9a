// Point-to-point ICP against known transforms: recovery, trimming of outliers, flags when it
// cannot finish, one clear error for bad input, the same result whatever the thread count.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/registration/icp.hpp"
#include "registration/global_cases.hpp"
#include "support/shapes.hpp"

namespace cloudforge {
namespace {

using test::rotation_error_deg;
const auto pose = test::rigid;

PointCloud moved(const PointCloud& c, const SimilarityTransform& t) {
  PointCloud out = c;
  for (auto& p : out.points) p = t.apply(p.cast<double>()).cast<float>();
  return out;
}

// The target, and a source that `truth` maps back onto it.
struct Case {
  PointCloud source, target;
  SimilarityTransform truth;
};

Case bumpy_case(double degrees) {
  Case c;
  c.target = test::bumpy_sphere(3000, 7);
  c.truth = pose(degrees, {1, 2, -1}, {0.05, -0.02, 0.03});
  c.source = moved(c.target, c.truth.inverse());
  return c;
}

TEST(Icp, RecoversASmallKnownMotion) {
  const Case c = bumpy_case(10);
  const IcpResult r = estimate_icp(c.source, c.target, {.max_correspondence_distance = 0.5});
  EXPECT_TRUE(r.converged);
  EXPECT_LT(rotation_error_deg(r.transform, c.truth), 0.01);
  EXPECT_LT((r.transform.translation - c.truth.translation).norm(), 1e-4);
  EXPECT_GT(r.fitness, 0.999);
  EXPECT_LT(r.inlier_rmse, 1e-4);
  EXPECT_EQ(r.transform.scale, 1.0);
}

TEST(Icp, AGoodInitialGuessIsWhereItStarts) {
  const Case c = bumpy_case(40);
  SimilarityTransform guess = pose(38, {1, 2, -1}, {0.05, -0.02, 0.03});
  const IcpResult r =
      estimate_icp(c.source, c.target, {.initial = guess, .max_correspondence_distance = 0.3});
  EXPECT_TRUE(r.converged);
  EXPECT_LT(rotation_error_deg(r.transform, c.truth), 0.01);
}

TEST(Icp, TrimmingIgnoresOutliersThatPlainIcpFollows) {
  Case c = bumpy_case(8);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-3, 3);
  for (int i = 0; i < 600; ++i) c.source.points.emplace_back(u(rng), u(rng), 2.5f + u(rng) / 6);
  c.source.set_unorganized();
  const IcpResult trimmed =
      estimate_icp(c.source, c.target, {.max_correspondence_distance = 10, .kept_fraction = 0.8});
  EXPECT_LT(rotation_error_deg(trimmed.transform, c.truth), 0.05);
  const IcpResult plain = estimate_icp(c.source, c.target, {.max_correspondence_distance = 10});
  EXPECT_GT(rotation_error_deg(plain.transform, c.truth), 0.5);  // the outliers pulled it away
}

TEST(Icp, StoppingEarlyIsFlaggedNotHidden) {
  const Case c = bumpy_case(20);
  const IcpResult one =
      estimate_icp(c.source, c.target, {.max_correspondence_distance = 0.5, .max_iterations = 1});
  EXPECT_FALSE(one.converged);
  EXPECT_EQ(one.iterations, 1u);
  // Nothing within reach: no pairs, no motion, flagged.
  const IcpResult far = estimate_icp(moved(c.source, pose(0, {0, 0, 1}, {100, 0, 0})), c.target,
                                     {.max_correspondence_distance = 0.1});
  EXPECT_FALSE(far.converged);
  EXPECT_EQ(far.fitness, 0.0);
  EXPECT_EQ(far.iterations, 0u);
}

TEST(Icp, TheRelativeRmseTestStopsWhenThePairsSettle) {
  Case c = bumpy_case(10);
  std::mt19937 rng(5);  // noise: the RMSE settles at its level instead of falling to 0
  std::normal_distribution<float> noise(0, 0.002f);
  for (auto& p : c.source.points) p += Eigen::Vector3f(noise(rng), noise(rng), noise(rng));
  const IcpOptions step{
      .max_correspondence_distance = 0.5, .max_iterations = 200, .min_step = 1e-12};
  IcpOptions rmse = step;
  rmse.relative_rmse_change = 1e-3;
  const IcpResult by_step = estimate_icp(c.source, c.target, step);
  const IcpResult by_rmse = estimate_icp(c.source, c.target, rmse);
  EXPECT_TRUE(by_rmse.converged);
  EXPECT_LT(by_rmse.iterations, by_step.iterations);
  EXPECT_LT(rotation_error_deg(by_rmse.transform, c.truth), 0.05);
  EXPECT_THROW(estimate_icp(c.source, c.target, {.relative_rmse_change = 1}), InvalidArgument);
}

TEST(Icp, BadInputIsOneClearError) {
  const Case c = bumpy_case(5);
  PointCloud empty;
  EXPECT_THROW(estimate_icp(empty, c.target), InvalidArgument);
  EXPECT_THROW(estimate_icp(c.source, empty), InvalidArgument);
  PointCloud nan = c.source;
  for (auto& p : nan.points) p.x() = NAN;
  EXPECT_THROW(estimate_icp(nan, c.target), InvalidArgument);
  EXPECT_THROW(estimate_icp(c.source, c.target, {.max_correspondence_distance = 0}),
               InvalidArgument);
  EXPECT_THROW(estimate_icp(c.source, c.target, {.kept_fraction = 0}), InvalidArgument);
}

TEST(Icp, SameResultWhateverTheThreadCount) {
  const Case c = bumpy_case(15);
  set_thread_limit(1);
  const IcpResult one = estimate_icp(c.source, c.target, {.max_correspondence_distance = 0.5});
  set_thread_limit(0);
  const IcpResult all = estimate_icp(c.source, c.target, {.max_correspondence_distance = 0.5});
  EXPECT_EQ(one.transform.matrix(), all.transform.matrix());
  EXPECT_EQ(one.iterations, all.iterations);
  EXPECT_EQ(one.inlier_rmse, all.inlier_rmse);
}

}  // namespace
}  // namespace cloudforge
