// Descriptor matching on synthetic descriptors whose true correspondences are known.
#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include "cloudforge/sfm/matching.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

namespace {

// n random RootSIFT-like descriptors (values 0..120, so squared sums stay moderate).
SiftFeatures random_features(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> v(0, 120);
  SiftFeatures f;
  f.keypoints.resize(n);
  f.descriptors.resize(n * kSiftDescriptorSize);
  for (auto& d : f.descriptors) d = static_cast<std::uint8_t>(v(rng));
  return f;
}

// Descriptor i of `from` with +-`noise` added, as a new feature appended to `to`.
void append_noisy(const SiftFeatures& from, std::size_t i, int noise, std::mt19937& rng,
                  SiftFeatures& to) {
  std::uniform_int_distribution<int> n(-noise, noise);
  to.keypoints.push_back({});
  for (std::size_t k = 0; k < kSiftDescriptorSize; ++k) {
    to.descriptors.push_back(
        static_cast<std::uint8_t>(std::clamp(from.descriptor(i)[k] + n(rng), 0, 255)));
  }
}

}  // namespace

TEST(SfmMatching, FindsTheTrueCorrespondencesSortedByA) {
  const SiftFeatures a = random_features(1500, 1);  // more than one GEMM block
  std::vector<std::uint32_t> perm(a.size());
  for (std::uint32_t i = 0; i < perm.size(); ++i) perm[i] = i;
  std::mt19937 rng(2);
  std::shuffle(perm.begin(), perm.end(), rng);
  SiftFeatures b;
  for (std::uint32_t j = 0; j < perm.size(); ++j) append_noisy(a, perm[j], 3, rng, b);
  const std::vector<KeypointMatch> m = match_descriptors(a, b);
  ASSERT_EQ(m.size(), a.size());
  for (std::size_t k = 0; k < m.size(); ++k) {
    EXPECT_EQ(m[k].a, k);
    EXPECT_EQ(perm[m[k].b], m[k].a);
  }
  EXPECT_EQ(match_descriptors(a, b), m);  // deterministic
}

TEST(SfmMatching, RatioTestDropsAmbiguousMatches) {
  const SiftFeatures a = random_features(20, 3);
  std::mt19937 rng(4);
  SiftFeatures b;
  for (std::size_t i = 0; i < a.size(); ++i) append_noisy(a, i, 2, rng, b);
  append_noisy(a, 5, 2, rng, b);  // a second near-copy of a[5]: a[5]'s match is ambiguous
  const auto has_a = [](const std::vector<KeypointMatch>& m, std::uint32_t i) {
    return std::any_of(m.begin(), m.end(), [&](const KeypointMatch& x) { return x.a == i; });
  };
  EXPECT_FALSE(has_a(match_descriptors(a, b), 5));
  EXPECT_EQ(match_descriptors(a, b).size(), 19u);
  // A ratio of 1 keeps it unless both distances tie.
  EXPECT_TRUE(has_a(match_descriptors(a, b, {.max_ratio = 1.0}), 5));
}

TEST(SfmMatching, CrossCheckKeepsOnlyMutualNearestNeighbours) {
  const SiftFeatures base = random_features(10, 5);
  std::mt19937 rng(6);
  SiftFeatures a, b;
  for (std::size_t i = 0; i < base.size(); ++i) append_noisy(base, i, 0, rng, b);
  for (std::size_t i = 0; i < base.size(); ++i) append_noisy(base, i, 1, rng, a);
  append_noisy(base, 3, 12, rng, a);  // a[10] is a worse copy of b[3]: b[3]'s nearest is a[3]
  const auto m = match_descriptors(a, b);
  EXPECT_EQ(m.size(), 10u);
  EXPECT_TRUE(std::none_of(m.begin(), m.end(), [](const KeypointMatch& x) { return x.a == 10; }));
  const auto one_way = match_descriptors(a, b, {.cross_check = false});
  ASSERT_EQ(one_way.size(), 11u);
  EXPECT_EQ(one_way.back(), (KeypointMatch{10, 3}));
}

TEST(SfmMatching, MaxDistanceDropsFarMatches) {
  const SiftFeatures a = random_features(30, 7);
  const SiftFeatures b = random_features(30, 8);  // unrelated: every distance is large
  EXPECT_FALSE(match_descriptors(a, b, {.max_ratio = 1.0, .max_distance = 2.0}).empty());
  EXPECT_TRUE(match_descriptors(a, b, {.max_ratio = 1.0}).empty());  // ~1.09 > 0.686
  EXPECT_TRUE(match_descriptors(a, b, {.max_ratio = 1.0, .max_distance = 0.5}).empty());
  EXPECT_TRUE(match_descriptors(a, SiftFeatures{}).empty());
}

TEST(SfmMatching, BadInputIsRefused) {
  SiftFeatures a = random_features(3, 9);
  EXPECT_EQ(test::invalid_option_of([&] { match_descriptors(a, a, {.max_ratio = 0}); }),
            "max_ratio");
  EXPECT_EQ(test::invalid_option_of([&] { match_descriptors(a, a, {.max_distance = -1}); }),
            "max_distance");
  a.descriptors.pop_back();
  EXPECT_EQ(test::invalid_option_of([&] { match_descriptors(a, a); }), "features a");
}

TEST(SfmMatching, ExhaustivePairs) {
  EXPECT_TRUE(exhaustive_pairs(1).empty());
  EXPECT_EQ(exhaustive_pairs(3), (std::vector<ImagePair>{{0, 1}, {0, 2}, {1, 2}}));
  EXPECT_EQ(exhaustive_pairs(100).size(), 4950u);
}

TEST(SfmMatching, RetrievalPairsImagesOfTheSameScene) {
  // 40 images of 4 scenes: each image sees 150 of its scene's 400 descriptors (with noise) and
  // 30 random ones. Images of one scene must find each other.
  std::vector<SiftFeatures> scenes;
  for (std::uint32_t s = 0; s < 4; ++s) scenes.push_back(random_features(400, 100 + s));
  std::mt19937 rng(12);
  std::vector<SiftFeatures> images;
  std::vector<std::size_t> scene_of;
  for (std::size_t i = 0; i < 40; ++i) {
    const std::size_t s = i % 4;
    SiftFeatures f;
    std::uniform_int_distribution<std::size_t> pick(0, 399);
    for (int k = 0; k < 150; ++k) append_noisy(scenes[s], pick(rng), 4, rng, f);
    const SiftFeatures noise = random_features(30, static_cast<std::uint32_t>(1000 + i));
    for (std::size_t k = 0; k < noise.size(); ++k) append_noisy(noise, k, 0, rng, f);
    images.push_back(f);
    scene_of.push_back(s);
  }
  const PairSelectionOptions options{
      .exhaustive_limit = 10, .neighbours = 5, .vocabulary_size = 16, .vocabulary_sample = 3000};
  const std::vector<ImagePair> pairs = select_image_pairs(images, options);
  ASSERT_FALSE(pairs.empty());
  std::size_t same = 0;
  std::vector<std::size_t> degree(images.size(), 0);
  for (const ImagePair& p : pairs) {
    ASSERT_LT(p.a, p.b);
    same += scene_of[p.a] == scene_of[p.b] ? 1 : 0;
    ++degree[p.a];
    ++degree[p.b];
  }
  EXPECT_EQ(same, pairs.size());
  for (std::size_t d : degree) EXPECT_GE(d, 5u);
  EXPECT_LT(pairs.size(), exhaustive_pairs(40).size() / 3);
  EXPECT_EQ(select_image_pairs(images, options), pairs);  // deterministic
  EXPECT_EQ(
      select_image_pairs(std::vector<SiftFeatures>(images.begin(), images.begin() + 10), options),
      exhaustive_pairs(10));
  EXPECT_EQ(test::invalid_option_of([&] { select_image_pairs(images, {.neighbours = 0}); }),
            "neighbours");
}
