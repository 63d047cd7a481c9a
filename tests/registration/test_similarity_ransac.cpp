// RANSAC over given point pairs (the photogrammetry merge's alignment): a scaled, rotated, noisy
// copy with half its pairs wrong, the rigid variant, determinism, flagged failure, bad input.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/registration/similarity_ransac.hpp"
#include "registration/global_cases.hpp"
#include "support/shapes.hpp"

namespace cloudforge {
namespace {

struct Pairs {
  std::vector<Eigen::Vector3f> source, target;
  std::vector<bool> truly_inlier;
  SimilarityTransform truth;
};

// 2000 pairs in a 2 m cube; every second target replaced by a random point of the target's box.
Pairs outlier_pairs(double scale, std::uint32_t seed) {
  Pairs p;
  p.truth = test::rigid(40, {1, 2, 3}, {1.5, -2, 0.5});
  p.truth.scale = scale;
  p.source = test::uniform_points(2000, seed, 1.0f);
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0, 0.002f);
  std::uniform_real_distribution<float> u(-3, 3);
  for (std::size_t i = 0; i < p.source.size(); ++i) {
    const Eigen::Vector3f moved = p.truth.apply(p.source[i].cast<double>()).cast<float>();
    const bool wrong = i % 2 == 1;
    const Eigen::Vector3f anywhere =
        Eigen::Vector3f(u(rng), u(rng), u(rng)) + p.truth.translation.cast<float>();
    const Eigen::Vector3f noisy = moved + Eigen::Vector3f(noise(rng), noise(rng), noise(rng));
    p.target.push_back(wrong ? anywhere : noisy);
    p.truly_inlier.push_back(!wrong);
  }
  return p;
}

TEST(SimilarityRansac, ScaleAndRotationThroughHalfWrongPairs) {
  const Pairs p = outlier_pairs(2.5, 3);
  const SimilarityRansacResult r =
      estimate_similarity_ransac(p.source, p.target, {.inlier_threshold = 0.02});
  ASSERT_TRUE(r.valid);
  EXPECT_NEAR(r.transform.scale / 2.5, 1.0, 1e-3);
  EXPECT_LT(test::rotation_error_deg(r.transform, p.truth), 0.5);
  EXPECT_LT((r.transform.translation - p.truth.translation).norm(), 0.01);
  std::size_t agree = 0;
  for (std::size_t i = 0; i < p.source.size(); ++i) agree += r.inliers[i] == p.truly_inlier[i];
  EXPECT_GT(agree, 1990u);  // a random wrong target may land within the threshold
  EXPECT_GE(r.inlier_count, 1000u);
  EXPECT_LT(r.rms, 0.02);
}

TEST(SimilarityRansac, RigidWhenAsked) {
  const Pairs p = outlier_pairs(1.0, 4);
  const SimilarityRansacResult r = estimate_similarity_ransac(
      p.source, p.target, {.inlier_threshold = 0.02, .with_scale = false});
  ASSERT_TRUE(r.valid);
  EXPECT_EQ(r.transform.scale, 1.0);
  EXPECT_LT(test::rotation_error_deg(r.transform, p.truth), 0.5);
}

TEST(SimilarityRansac, SameBitsWhateverTheThreadCount) {
  const Pairs p = outlier_pairs(2.5, 5);
  set_thread_limit(1);
  const SimilarityRansacResult one = estimate_similarity_ransac(p.source, p.target);
  set_thread_limit(0);
  const SimilarityRansacResult all = estimate_similarity_ransac(p.source, p.target);
  EXPECT_EQ(one.transform.matrix(), all.transform.matrix());
  EXPECT_EQ(one.inliers, all.inliers);
  EXPECT_EQ(one.rms, all.rms);
  EXPECT_EQ(one.iterations, all.iterations);
}

TEST(SimilarityRansac, CollinearPairsAreFlaggedNotFitted) {
  std::vector<Eigen::Vector3f> line, moved;
  for (int i = 0; i < 50; ++i) {
    line.emplace_back(static_cast<float>(i), 0, 0);
    moved.emplace_back(0, static_cast<float>(i), 1);
  }
  const SimilarityRansacResult r = estimate_similarity_ransac(line, moved, {.max_iterations = 100});
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(r.inlier_count, 0u);
  EXPECT_EQ(r.transform.matrix(), Eigen::Matrix4d::Identity());
}

TEST(SimilarityRansac, BadInputIsOneClearError) {
  const Pairs p = outlier_pairs(2.5, 6);
  const auto fails = [](auto call, const std::string& option) {
    try {
      call();
      ADD_FAILURE() << "no error for " << option;
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(e.option(), option);
    }
  };
  const std::span<const Eigen::Vector3f> s(p.source), t(p.target);
  fails([&] { estimate_similarity_ransac(s, t.first(10)); }, "target");
  std::vector<Eigen::Vector3f> nan(5, Eigen::Vector3f::Constant(NAN));
  fails([&] { estimate_similarity_ransac(nan, t.first(5)); }, "source");
  fails([&] { estimate_similarity_ransac(s, t, {.inlier_threshold = 0}); }, "inlier_threshold");
  fails([&] { estimate_similarity_ransac(s, t, {.max_iterations = 0}); }, "max_iterations");
  fails([&] { estimate_similarity_ransac(s, t, {.confidence = 0}); }, "confidence");
}

}  // namespace
}  // namespace cloudforge
