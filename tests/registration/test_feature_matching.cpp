// Nearest neighbours in descriptor space: exact answers on small hand-made histograms (ties,
// reciprocity, non-finite rows) and the errors for mismatched inputs.
#include <cmath>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/registration/feature_matching.hpp"

namespace cloudforge {
namespace {

// Two-bin histograms from (a, b) rows.
FeatureHistograms rows(std::initializer_list<std::pair<float, float>> values) {
  FeatureHistograms h{.bins = 2};
  for (const auto& [a, b] : values) {
    h.values.push_back(a);
    h.values.push_back(b);
  }
  return h;
}

TEST(FeatureMatching, NearestTargetPerSourceTiesToTheLowerIndex) {
  const FeatureHistograms source = rows({{0, 0}, {10, 10}, {NAN, 1}, {5, 5.2f}});
  const FeatureHistograms target = rows({{9, 9}, {1, 1}, {1, 1}, {5, 5}});
  const std::vector<FeatureCorrespondence> m = match_features(source, target);
  // Source 2 is not finite: never matched. Target 1 and 2 tie for source 0: 1 wins.
  const std::vector<FeatureCorrespondence> expected{{0, 1}, {1, 0}, {3, 3}};
  EXPECT_EQ(m, expected);
}

TEST(FeatureMatching, MutualKeepsOnlyReciprocalPairs) {
  // Sources 0 and 1 both prefer target 0, which prefers source 1.
  const FeatureHistograms source = rows({{0, 0}, {1, 1}, {8, 8}});
  const FeatureHistograms target = rows({{1.2f, 1.2f}, {8, 8.5f}});
  const std::vector<FeatureCorrespondence> expected{{1, 0}, {2, 1}};
  EXPECT_EQ(match_features(source, target, {.mutual = true}), expected);
  EXPECT_EQ(match_features(source, target).size(), 3u);
}

TEST(FeatureMatching, ManyRowsMatchTheirOwnCopies) {
  FeatureHistograms h{.bins = 33};
  for (int i = 0; i < 500; ++i) {
    for (int b = 0; b < 33; ++b) h.values.push_back(std::sin(static_cast<float>(i * 33 + b)));
  }
  const auto m = match_features(h, h, {.mutual = true});
  ASSERT_EQ(m.size(), 500u);
  for (std::uint32_t i = 0; i < 500; ++i) EXPECT_EQ(m[i], (FeatureCorrespondence{i, i}));
}

TEST(FeatureMatching, MismatchedHistogramsAreOneClearError) {
  const FeatureHistograms two = rows({{0, 0}});
  FeatureHistograms three{.bins = 3, .values = {0, 0, 0}};
  EXPECT_THROW(match_features(two, three), InvalidArgument);
  EXPECT_THROW(match_features(FeatureHistograms{}, two), InvalidArgument);
  FeatureHistograms partial{.bins = 2, .values = {0, 0, 1}};
  EXPECT_THROW(match_features(partial, two), InvalidArgument);
  EXPECT_TRUE(match_features(two, FeatureHistograms{.bins = 2}).empty());
}

}  // namespace
}  // namespace cloudforge
