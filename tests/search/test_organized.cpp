// Pixel-window neighbourhoods of organized clouds against a brute-force scan of every pixel.
#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/search/organized.hpp"

using namespace cloudforge;

namespace {

// A depth-camera-like organized cloud: a wavy surface with holes (NaN pixels).
PointCloud organized_cloud(std::uint32_t width, std::uint32_t height, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> noise(-0.01f, 0.01f);
  std::uniform_int_distribution<int> hole(0, 9);
  PointCloud c;
  c.width = width;
  c.height = height;
  c.points.resize(static_cast<std::size_t>(width) * height);
  for (std::uint32_t r = 0; r < height; ++r) {
    for (std::uint32_t col = 0; col < width; ++col) {
      const float x = static_cast<float>(col) * 0.01f, y = static_cast<float>(r) * 0.01f;
      Eigen::Vector3f p(x, y, 1.0f + 0.2f * std::sin(x * 20) + noise(rng));
      if (hole(rng) == 0) p = Eigen::Vector3f::Constant(std::nanf(""));
      c.points[static_cast<std::size_t>(r) * width + col] = p;
    }
  }
  return c;
}

std::vector<Neighbor> brute_force(const PointCloud& c, std::size_t index,
                                  const OrganizedNeighborhood& hood) {
  std::vector<Neighbor> out;
  const Eigen::Vector3f& q = c.points[index];
  if (!q.allFinite()) return out;
  const long w = c.width, row = static_cast<long>(index) / w, col = static_cast<long>(index) % w;
  const long r = static_cast<long>(hood.half_window);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const long ri = static_cast<long>(i) / w, ci = static_cast<long>(i) % w;
    if (std::labs(ri - row) > r || std::labs(ci - col) > r) continue;
    if (!c.points[i].allFinite()) continue;
    const float d = squared_distance(c.points[i], q);
    if (hood.radius > 0 && d > hood.radius * hood.radius) continue;
    out.push_back({static_cast<std::uint32_t>(i), d});
  }
  std::sort(out.begin(), out.end(), [](const Neighbor& a, const Neighbor& b) {
    return a.squared_distance != b.squared_distance ? a.squared_distance < b.squared_distance
                                                    : a.index < b.index;
  });
  return out;
}

}  // namespace

TEST(OrganizedNeighbors, WindowMatchesBruteForce) {
  const PointCloud c = organized_cloud(37, 23, 1);
  std::vector<Neighbor> got;
  for (const OrganizedNeighborhood hood :
       {OrganizedNeighborhood{0, 0}, OrganizedNeighborhood{1, 0}, OrganizedNeighborhood{3, 0},
        OrganizedNeighborhood{2, 0.025f}, OrganizedNeighborhood{50, 0.05f}}) {
    for (std::size_t i = 0; i < c.size(); ++i) {
      organized_neighbors(c, i, hood, got);
      ASSERT_EQ(got, brute_force(c, i, hood)) << "pixel " << i << " half " << hood.half_window;
      if (c.points[i].allFinite()) {
        ASSERT_FALSE(got.empty());
        EXPECT_EQ(got[0].index, i);  // the query itself, at distance 0
      }
    }
  }
}

TEST(OrganizedNeighbors, AllPixelsInParallelMatchOneByOne) {
  const PointCloud c = organized_cloud(320, 240, 2);
  const OrganizedNeighborhood hood{2, 0.03f};
  set_thread_limit(1);
  const NeighborLists one = organized_neighbors_all(c, hood);
  set_thread_limit(0);
  const NeighborLists all = organized_neighbors_all(c, hood);
  ASSERT_EQ(all.size(), c.size());
  EXPECT_EQ(one.offsets, all.offsets);
  EXPECT_EQ(one.items, all.items);
  std::vector<Neighbor> got;
  for (std::size_t i = 0; i < c.size(); i += 97) {
    organized_neighbors(c, i, hood, got);
    const auto list = all.of(i);
    ASSERT_EQ(std::vector<Neighbor>(list.begin(), list.end()), got) << i;
  }
}

TEST(OrganizedNeighbors, RejectsUnorganizedCloudsAndBadArguments) {
  PointCloud flat = organized_cloud(10, 1, 3);
  std::vector<Neighbor> got;
  try {
    organized_neighbors(flat, 0, {}, got);
    ADD_FAILURE() << "no throw for an unorganized cloud";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.option(), "cloud");
  }
  EXPECT_THROW(organized_neighbors_all(flat, {}), InvalidArgument);
  PointCloud c = organized_cloud(10, 5, 4);
  EXPECT_THROW(organized_neighbors(c, 50, {}, got), InvalidArgument);
  EXPECT_THROW(organized_neighbors(c, 0, {1, -1.0f}, got), InvalidArgument);
  c.points.pop_back();  // width * height no longer matches
  EXPECT_THROW(organized_neighbors(c, 0, {}, got), InvalidArgument);
}
