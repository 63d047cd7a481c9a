// estimate_similarity (Umeyama): known transforms recovered, weights honoured, reflections and
// degenerate inputs refused or flagged.
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/registration/similarity.hpp"

namespace cloudforge {
namespace {

std::vector<Eigen::Vector3f> random_points(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<Eigen::Vector3f> p(n);
  for (auto& x : p) x = {u(rng), u(rng), u(rng)};
  return p;
}

SimilarityTransform known(double scale) {
  SimilarityTransform t;
  t.scale = scale;
  t.rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()).matrix();
  t.translation = {0.3, -1.2, 2.0};
  return t;
}

std::vector<Eigen::Vector3f> transformed(const SimilarityTransform& t,
                                         const std::vector<Eigen::Vector3f>& p) {
  std::vector<Eigen::Vector3f> out;
  for (const auto& x : p) out.push_back(t.apply(x.cast<double>()).cast<float>());
  return out;
}

double rotation_error_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180 / M_PI;
}

TEST(Similarity, RecoversAKnownSimilarityAndRigidTransform) {
  const auto src = random_points(500, 1);
  for (double scale : {1.0, 2.5, 0.01}) {
    const SimilarityTransform truth = known(scale);
    const SimilarityEstimate e = estimate_similarity(src, transformed(truth, src));
    EXPECT_NEAR(e.transform.scale, scale, 1e-6 * scale);
    EXPECT_LT(rotation_error_deg(e.transform.rotation, truth.rotation), 1e-4);
    EXPECT_LT((e.transform.translation - truth.translation).norm(), 1e-5);
    EXPECT_LT(e.rms, 1e-5 * std::max(scale, 1.0));
    EXPECT_DOUBLE_EQ(e.weight, 500);
  }
  // Rigid: the scale stays 1 and the rotation is still right on scaled data.
  const SimilarityTransform truth = known(1.0);
  const SimilarityEstimate rigid =
      estimate_similarity(src, transformed(truth, src), {}, {.with_scale = false});
  EXPECT_EQ(rigid.transform.scale, 1.0);
  EXPECT_LT(rotation_error_deg(rigid.transform.rotation, truth.rotation), 1e-4);
}

TEST(Similarity, ZeroWeightsRemoveOutliersExactly) {
  const auto src = random_points(200, 2);
  const SimilarityTransform truth = known(1.7);
  auto dst = transformed(truth, src);
  std::vector<double> w(src.size(), 1.0);
  for (std::size_t i = 0; i < src.size(); i += 2) {
    dst[i] += Eigen::Vector3f(5, -3, 2);  // half the pairs are wrong
    w[i] = 0;
  }
  const SimilarityEstimate e = estimate_similarity(src, dst, w);
  EXPECT_NEAR(e.transform.scale, 1.7, 1e-6);
  EXPECT_LT(rotation_error_deg(e.transform.rotation, truth.rotation), 1e-4);
  EXPECT_DOUBLE_EQ(e.weight, 100);
  // Unweighted, the same pairs give a visibly wrong answer: the weights are what mattered.
  EXPECT_GT(estimate_similarity(src, dst).rms, 1.0);
}

TEST(Similarity, AMirroredTargetGivesAProperRotationNotAReflection) {
  const auto src = random_points(100, 3);
  auto dst = src;
  for (auto& p : dst) p.z() = -p.z();
  const SimilarityEstimate e = estimate_similarity(src, dst, {}, {.with_scale = false});
  EXPECT_NEAR(e.transform.rotation.determinant(), 1.0, 1e-12);
  EXPECT_GT(e.rms, 0.1);  // no rotation maps a point set onto its mirror image
}

TEST(Similarity, PlanarSourcesAreFineCollinearOnesAreRefused) {
  std::vector<Eigen::Vector3f> plane, line;
  for (int i = 0; i < 30; ++i) {
    plane.emplace_back(static_cast<float>(i % 6), static_cast<float>(i / 6), 0.f);
    line.emplace_back(static_cast<float>(i), 2.f * static_cast<float>(i), 0.f);
  }
  const SimilarityTransform truth = known(1.0);
  const SimilarityEstimate e = estimate_similarity(plane, transformed(truth, plane));
  EXPECT_LT(rotation_error_deg(e.transform.rotation, truth.rotation), 1e-4);
  EXPECT_THROW(estimate_similarity(line, transformed(truth, line)), InvalidArgument);
  const std::vector<Eigen::Vector3f> same(10, Eigen::Vector3f(1, 2, 3));
  EXPECT_THROW(estimate_similarity(same, same), InvalidArgument);
}

TEST(Similarity, BadInputIsOneClearError) {
  const auto src = random_points(10, 4);
  const auto dst = random_points(9, 5);
  EXPECT_THROW(estimate_similarity(src, dst), InvalidArgument);
  const std::vector<double> negative(10, -1.0);
  EXPECT_THROW(estimate_similarity(src, src, negative), InvalidArgument);
  std::vector<double> two(10, 0.0);
  two[0] = two[1] = 1;
  EXPECT_THROW(estimate_similarity(src, src, two), InvalidArgument);  // 2 pairs: too few
  auto nan = src;
  nan[3].x() = NAN;
  EXPECT_THROW(estimate_similarity(nan, src), InvalidArgument);
  std::vector<double> skip_nan(10, 1.0);
  skip_nan[3] = 0;  // a NaN pair with weight 0 is simply not used
  EXPECT_NO_THROW(estimate_similarity(nan, src, skip_nan));
}

}  // namespace
}  // namespace cloudforge
