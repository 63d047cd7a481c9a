// The sample consensus engine on a known plane with noise and 30% outliers: every method finds
// it, the refit is accurate, the iteration count adapts, and the thread count changes nothing.
#include <algorithm>

#include <gtest/gtest.h>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/segmentation/sample_consensus.hpp"
#include "segmentation/sac_scenes.hpp"

namespace cloudforge {
namespace {

const Eigen::Vector3d kNormal = Eigen::Vector3d(0.3, -0.2, 0.9).normalized();
constexpr double kOffset = -0.25;
constexpr std::size_t kOnPlane = 7000, kOutliers = 3000;

PointCloud plane_scene(std::size_t scale = 1, std::uint32_t seed = 5) {
  return test::shape_scene(test::plane_surface(kNormal, kOffset), kOnPlane * scale,
                           kOutliers * scale, 0.003, seed);
}

// Fraction of the true plane points [0, kOnPlane) among the result's inliers.
double recall(const SacResult& r, std::size_t on_plane) {
  std::size_t hit = 0;
  for (std::size_t i : r.inliers) hit += i < on_plane ? 1 : 0;
  return static_cast<double>(hit) / static_cast<double>(on_plane);
}

class EveryMethod : public ::testing::TestWithParam<SacMethod> {};

TEST_P(EveryMethod, FindsThePlaneWithinTolerances) {
  const PointCloud cloud = plane_scene();
  const SacResult r =
      estimate_sample_consensus(cloud, {.method = GetParam(), .distance_threshold = 0.01});
  ASSERT_EQ(r.coefficients.size(), 4u) << r.note;
  Eigen::Vector3d n(r.coefficients[0], r.coefficients[1], r.coefficients[2]);
  EXPECT_NEAR(n.norm(), 1.0, 1e-9);
  double d = r.coefficients[3];
  if (n.dot(kNormal) < 0) n = -n, d = -d;
  EXPECT_LT(test::axis_angle_deg(n, kNormal), 0.2);  // degrees
  EXPECT_NEAR(d, kOffset, 0.001);                    // metres
  // Noise sigma 3 mm, threshold 1 cm: nearly every plane point, and the ~1% of the outliers
  // that fall in the 2 cm slab.
  EXPECT_GT(recall(r, kOnPlane), 0.99);
  EXPECT_LT(r.inlier_count, kOnPlane + 100);
  EXPECT_EQ(r.inlier_count, r.inliers.size());
  EXPECT_TRUE(std::is_sorted(r.inliers.begin(), r.inliers.end()));
  EXPECT_TRUE(r.converged);
  // 70% inliers, samples of 3, confidence 0.99: about 11 draws needed (rounded up to a batch).
  EXPECT_LE(r.iterations, 40u);
  EXPECT_TRUE(r.note.empty());
}

INSTANTIATE_TEST_SUITE_P(SampleConsensus, EveryMethod,
                         ::testing::Values(SacMethod::Ransac, SacMethod::Msac, SacMethod::Mlesac,
                                           SacMethod::LoRansac));

TEST(SampleConsensus, MaxIterationsCapsTheSearchAndSaysItDidNotConverge) {
  const PointCloud cloud = plane_scene();
  const SacResult r =
      estimate_sample_consensus(cloud, {.max_iterations = 3, .confidence = 0.999999999});
  EXPECT_EQ(r.iterations, 3u);
  EXPECT_FALSE(r.converged);
}

TEST(SampleConsensus, RefineImprovesOnTheBestSample) {
  const PointCloud cloud = plane_scene();
  const SacResult raw = estimate_sample_consensus(cloud, {.refine = false});
  const SacResult fit = estimate_sample_consensus(cloud, {.refine = true});
  const auto angle = [](const SacResult& r) {
    return test::axis_angle_deg({r.coefficients[0], r.coefficients[1], r.coefficients[2]}, kNormal);
  };
  EXPECT_LE(angle(fit), angle(raw) + 1e-9);
  EXPECT_LT(angle(fit), 0.1);
}

TEST(SampleConsensus, LocalOptimisationNeverEndsBelowPlainRansac) {
  const PointCloud cloud = plane_scene(1, 21);
  const SacResult plain = estimate_sample_consensus(cloud, {.seed = 3, .refine = false});
  const SacResult lo =
      estimate_sample_consensus(cloud, {.method = SacMethod::LoRansac, .seed = 3, .refine = false});
  EXPECT_GE(lo.inlier_count, plain.inlier_count);
  EXPECT_GT(recall(lo, kOnPlane), 0.99);
}

TEST(SampleConsensus, NormalWeightedPlaneRejectsPointsWhoseNormalsDisagree) {
  // The outliers' normals are random: blended with weight 0.1, the ~1% of them inside the
  // plane's slab no longer pass.
  const PointCloud cloud = plane_scene();
  const auto outliers = [](const SacResult& r) {
    return std::count_if(r.inliers.begin(), r.inliers.end(),
                         [](std::size_t i) { return i >= kOnPlane; });
  };
  const SacResult plain = estimate_sample_consensus(cloud, {});
  const SacResult blended =
      estimate_sample_consensus(cloud, {.use_normals = true, .normal_distance_weight = 0.1});
  EXPECT_GT(outliers(plain), 10);
  EXPECT_LT(outliers(blended), outliers(plain) / 5);
  EXPECT_GT(recall(blended, kOnPlane), 0.97);
}

TEST(SampleConsensus, SameModelBitForBitOnEveryThreadCount) {
  // 40000 points: many scoring blocks, so the parallel split really differs.
  const PointCloud cloud = plane_scene(4, 9);
  for (SacMethod method :
       {SacMethod::Ransac, SacMethod::Msac, SacMethod::Mlesac, SacMethod::LoRansac}) {
    const SacOptions o{.method = method, .seed = 42};
    set_thread_limit(1);
    const SacResult one = estimate_sample_consensus(cloud, o);
    set_thread_limit(0);
    const SacResult all = estimate_sample_consensus(cloud, o);
    EXPECT_EQ(one.coefficients, all.coefficients) << name_of<SacMethod>(kSacMethodNames, method);
    EXPECT_EQ(one.inliers, all.inliers);
    EXPECT_EQ(one.iterations, all.iterations);
  }
}

TEST(SampleConsensus, SeedsDrawDifferentlyButAgree) {
  const PointCloud cloud = plane_scene();
  const SacResult a = estimate_sample_consensus(cloud, {.seed = 1, .refine = false});
  const SacResult b = estimate_sample_consensus(cloud, {.seed = 2, .refine = false});
  EXPECT_NE(a.coefficients, b.coefficients);
  EXPECT_NEAR(static_cast<double>(a.inlier_count), static_cast<double>(b.inlier_count), 150);
}

TEST(SampleConsensus, IndicesRestrictTheSearch) {
  const PointCloud cloud = plane_scene();
  std::vector<std::size_t> outliers_only;
  for (std::size_t i = kOnPlane; i < cloud.points.size(); ++i) outliers_only.push_back(i);
  const SacResult r = estimate_sample_consensus_on(cloud, outliers_only, {});
  for (std::size_t i : r.inliers) EXPECT_GE(i, kOnPlane);
  // Uniform noise: the best plane holds only a few percent of the 3000 points.
  EXPECT_LT(r.inlier_count, 300u);
}

TEST(SampleConsensus, NanPointsAreSkippedAndNeverInliers) {
  PointCloud cloud = plane_scene();
  for (std::size_t i = 0; i < cloud.points.size(); i += 7) {
    cloud.points[i].y() = std::numeric_limits<float>::quiet_NaN();
  }
  const SacResult r = estimate_sample_consensus(cloud, {});
  for (std::size_t i : r.inliers) EXPECT_NE(i % 7, 0u);
  EXPECT_GT(recall(r, kOnPlane), 0.99 * 6.0 / 7.0);
}

}  // namespace
}  // namespace cloudforge
