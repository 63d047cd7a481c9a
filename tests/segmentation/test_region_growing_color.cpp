// Colour region growing on a plane of colour patches: growing by point colour, merging of
// similar neighbouring regions, small regions merged into their neighbour, and bad input.
#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/segmentation/region_growing.hpp"

namespace cloudforge {
namespace {

// A 60 x 40 grid (1 cm) on z = 0: the left half red, the right half blue, colour noise of +-4;
// `patch` colours a 4 x 4 square in the red half (points with x in [10, 14), y in [10, 14)).
PointCloud two_halves(Rgb8 patch = {200, 20, 20}) {
  PointCloud cloud;
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> noise(-4, 4);
  const auto jitter = [&](int v) {
    return static_cast<std::uint8_t>(std::clamp(v + noise(rng), 0, 255));
  };
  for (int x = 0; x < 60; ++x) {
    for (int y = 0; y < 40; ++y) {
      cloud.points.emplace_back(0.01f * static_cast<float>(x), 0.01f * static_cast<float>(y), 0.f);
      const bool in_patch = x >= 10 && x < 14 && y >= 10 && y < 14;
      const Rgb8 base = in_patch ? patch : x < 30 ? Rgb8{200, 20, 20} : Rgb8{20, 20, 200};
      cloud.colors.push_back({jitter(base.r), jitter(base.g), jitter(base.b)});
    }
  }
  cloud.set_unorganized();
  return cloud;
}

std::size_t index_of(int x, int y) {
  return static_cast<std::size_t>(x * 40 + y);
}

TEST(ColorRegionGrowing, SplitsTheTwoColours) {
  const Clusters c = estimate_color_region_growing(two_halves());
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.indices[0].size(), 1200u);
  EXPECT_EQ(c.labels[index_of(0, 0)], 0);
  EXPECT_EQ(c.labels[index_of(29, 39)], 0);
  EXPECT_EQ(c.labels[index_of(30, 0)], 1);
}

TEST(ColorRegionGrowing, SimilarNeighbouringRegionsMergeDissimilarOnesDoNot) {
  // A patch 40 units off red: never grown into (point threshold 15 > the noise's 14 within a
  // colour, < 32 across), merged by region colour under 45, kept apart under 30.
  const PointCloud cloud = two_halves({240, 20, 20});
  const Clusters merged = estimate_color_region_growing(
      cloud, {.point_color_threshold = 15, .region_color_threshold = 45});
  ASSERT_EQ(merged.size(), 2u);
  EXPECT_EQ(merged.labels[index_of(11, 11)], merged.labels[index_of(0, 0)]);
  const Clusters apart = estimate_color_region_growing(
      cloud, {.point_color_threshold = 15, .region_color_threshold = 30});
  ASSERT_EQ(apart.size(), 3u);
  EXPECT_EQ(apart.indices[apart.labels[index_of(11, 11)]].size(), 16u);
}

TEST(ColorRegionGrowing, SmallRegionsJoinTheirNearestNeighbour) {
  const PointCloud cloud = two_halves({20, 200, 20});  // a green patch: never similar
  const Clusters kept = estimate_color_region_growing(cloud);
  ASSERT_EQ(kept.size(), 3u);
  const Clusters joined = estimate_color_region_growing(cloud, {.min_cluster_size = 50});
  ASSERT_EQ(joined.size(), 2u);
  EXPECT_EQ(joined.labels[index_of(11, 11)], joined.labels[index_of(0, 0)]);
  const Clusters capped = estimate_color_region_growing(cloud, {.max_cluster_size = 1000});
  EXPECT_EQ(capped.size(), 1u);  // the patch alone; both halves are too large
  EXPECT_EQ(capped.dropped, 2u);
}

TEST(ColorRegionGrowing, BadInputNamesTheOption) {
  PointCloud cloud = two_halves();
  const auto option_of = [&](const PointCloud& c, const ColorRegionGrowingOptions& o) {
    try {
      estimate_color_region_growing(c, o);
    } catch (const InvalidArgument& e) {
      return e.option();
    }
    return std::string("none");
  };
  PointCloud grey = cloud;
  grey.colors.clear();
  EXPECT_EQ(option_of(grey, {}), "colors");
  EXPECT_EQ(option_of(PointCloud{}, {}), "cloud");
  EXPECT_EQ(option_of(cloud, {.point_color_threshold = -1}), "point_color_threshold");
  EXPECT_EQ(option_of(cloud, {.region_color_threshold = std::nan("")}), "region_color_threshold");
  EXPECT_EQ(option_of(cloud, {.distance_threshold = 0}), "distance_threshold");
  EXPECT_EQ(option_of(cloud, {.k = 40, .region_neighbors = 20}), "region_neighbors");
  EXPECT_EQ(option_of(cloud, {.min_cluster_size = 9, .max_cluster_size = 8}), "max_cluster_size");
}

}  // namespace
}  // namespace cloudforge
