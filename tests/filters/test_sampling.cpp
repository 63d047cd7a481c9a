// Uniform, random, farthest-point and every-n-th sampling against brute-force definitions.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/filters/sampling.hpp"
#include "cloudforge/search/kdtree.hpp"
#include "cloudforge/search/voxel_hash.hpp"
#include "support/shapes.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

namespace {

// random_cloud with x NaN in every 17th point from 2.
PointCloud cloud_with_nans(std::size_t n, std::uint32_t seed) {
  return test::random_cloud_with_nans(n, seed, 0, 2, 17);
}

}  // namespace

TEST(SamplingUniform, NearestToVoxelCentreMatchesBruteForce) {
  const PointCloud c = cloud_with_nans(20000, 1);
  for (const UniformSamplingOptions& o :
       {UniformSamplingOptions{.voxel_size = 1.5f},
        UniformSamplingOptions{.voxel_size = 0.8f, .origin = Eigen::Vector3f(0.2f, 0.1f, -0.4f)}}) {
    const VoxelLattice lattice{o.voxel_size, o.origin};
    const Eigen::Vector3d origin =
        o.origin ? Eigen::Vector3d(o.origin->cast<double>()) : Eigen::Vector3d::Zero();
    std::map<VoxelKey, std::size_t> best;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!c.points[i].allFinite()) continue;
      const VoxelKey k = voxel_key(c.points[i], lattice);
      const Eigen::Vector3d centre =
          origin +
          o.voxel_size * (Eigen::Vector3d(static_cast<double>(k.x), static_cast<double>(k.y),
                                          static_cast<double>(k.z)) +
                          Eigen::Vector3d::Constant(0.5));
      auto dist = [&](std::size_t j) {
        return (c.points[j].cast<double>() - centre).squaredNorm();
      };
      const auto it = best.find(k);
      if (it == best.end()) {
        best[k] = i;
      } else if (dist(i) < dist(it->second)) {
        it->second = i;
      }
    }
    std::vector<std::size_t> want;
    for (const auto& [k, i] : best) want.push_back(i);
    EXPECT_EQ(uniform_sample_indices(c, o), want);
    EXPECT_TRUE(uniform_sample(c, o).identical_to(c.select(want)));
  }
  EXPECT_THROW(uniform_sample(c, {.voxel_size = 0}), InvalidArgument);
}

TEST(SamplingRandom, DeterministicWithoutDuplicatesInOriginalOrder) {
  const PointCloud c = cloud_with_nans(5000, 2);
  const auto a = random_sample_indices(c, {.count = 700, .seed = 42});
  const auto b = random_sample_indices(c, {.count = 700, .seed = 42});
  const auto other = random_sample_indices(c, {.count = 700, .seed = 43});
  EXPECT_EQ(a, b);
  EXPECT_NE(a, other);
  ASSERT_EQ(a.size(), 700u);
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
  EXPECT_EQ(std::adjacent_find(a.begin(), a.end()), a.end());  // sorted + no equal neighbours
  for (const std::size_t i : a) EXPECT_TRUE(c.points[i].allFinite());
  EXPECT_TRUE(random_sample(c, {.count = 700, .seed = 42}).identical_to(c.select(a)));
  // Asking for more than there is returns every finite point.
  const auto all = random_sample_indices(c, {.count = 100000});
  EXPECT_EQ(all.size(), count_finite(c));
  EXPECT_TRUE(random_sample_indices(c, {.count = 0}).empty());
  EXPECT_TRUE(random_sample_indices(PointCloud{}, {.count = 5}).empty());
}

TEST(SamplingRandom, EveryPointIsEquallyLikely) {
  PointCloud c;
  c.points.assign(200, Eigen::Vector3f(1, 2, 3));
  std::vector<int> hits(200, 0);
  for (std::uint64_t seed = 0; seed < 2000; ++seed) {
    for (const std::size_t i : random_sample_indices(c, {.count = 50, .seed = seed})) ++hits[i];
  }
  // Each point is drawn with probability 1/4: 500 +- 19 (one standard deviation).
  for (std::size_t i = 0; i < hits.size(); ++i) {
    EXPECT_GT(hits[i], 400) << i;
    EXPECT_LT(hits[i], 600) << i;
  }
}

namespace {

// Checks by brute force that each selected point is the farthest (lowest index on ties) from the
// ones selected before it.
void expect_farthest_order(const PointCloud& c, const std::vector<std::size_t>& picked) {
  for (std::size_t k = 1; k < picked.size(); ++k) {
    float best = -1;
    std::size_t arg = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!c.points[i].allFinite()) continue;
      if (std::find(picked.begin(), picked.begin() + static_cast<long>(k), i) !=
          picked.begin() + static_cast<long>(k)) {
        continue;
      }
      float nearest = INFINITY;
      for (std::size_t j = 0; j < k; ++j) {
        nearest = std::min(nearest, squared_distance(c.points[i], c.points[picked[j]]));
      }
      if (nearest > best) {
        best = nearest;
        arg = i;
      }
    }
    ASSERT_EQ(picked[k], arg) << "selection " << k;
  }
}

}  // namespace

TEST(SamplingFarthestPoint, EachPointIsFarthestFromThoseBefore) {
  PointCloud c = cloud_with_nans(600, 3);
  for (std::size_t i = 0; i < 200; ++i) {
    c.points[i] = Eigen::Vector3f(static_cast<float>(i % 5), static_cast<float>((i / 5) % 5),
                                  static_cast<float>(i / 25));
  }
  const auto picked = farthest_point_sample_indices(c, {.count = 80, .start_index = 7});
  ASSERT_EQ(picked.size(), 80u);
  EXPECT_EQ(picked[0], 7u);
  expect_farthest_order(c, picked);
  // A pure grid with duplicates: exact ties at the farthest distance on almost every step.
  PointCloud grid;
  for (int i = 0; i < 300; ++i) {
    grid.points.emplace_back(static_cast<float>(i % 6), static_cast<float>((i / 6) % 6),
                             static_cast<float>((i / 36) % 6));
  }
  const auto on_grid = farthest_point_sample_indices(grid, {.count = 120, .start_index = 0});
  ASSERT_EQ(on_grid.size(), 120u);
  expect_farthest_order(grid, on_grid);
  // Large enough for several parallel chunks: ties between chunks go to the lowest index too.
  // Starting at the centre of a 41^3 grid, the 8 corners tie and lie in different chunks.
  PointCloud big;
  for (int i = 0; i < 41 * 41 * 41; ++i) {
    big.points.emplace_back(static_cast<float>(i % 41), static_cast<float>((i / 41) % 41),
                            static_cast<float>(i / (41 * 41)));
  }
  const std::size_t centre = 20 + 20 * 41 + 20 * 41 * 41;
  const auto corners = farthest_point_sample_indices(big, {.count = 12, .start_index = centre});
  EXPECT_EQ(corners[1], 0u);
  expect_farthest_order(big, corners);
  EXPECT_TRUE(
      farthest_point_sample(c, {.count = 80, .start_index = 7}).identical_to(c.select(picked)));
  // More than there is: every finite point once.
  const auto all = farthest_point_sample_indices(c, {.count = 10000});
  EXPECT_EQ(all.size(), count_finite(c));
  EXPECT_EQ(std::set<std::size_t>(all.begin(), all.end()).size(), all.size());
  // The start must be a finite point.
  EXPECT_THROW(farthest_point_sample_indices(c, {.start_index = 206}), InvalidArgument);
  EXPECT_THROW(farthest_point_sample_indices(c, {.start_index = 600}), InvalidArgument);
  EXPECT_TRUE(farthest_point_sample_indices(PointCloud{}, {}).empty());
}

TEST(SamplingFarthestPoint, ReportsProgressAndCancels) {
  const PointCloud c = cloud_with_nans(2000, 6);
  double last = -1;
  std::size_t calls = 0;
  Progress progress;
  progress.report = [&](double f, std::string_view) {
    EXPECT_GE(f, last);
    last = f;
    ++calls;
  };
  farthest_point_sample_indices(c, {.count = 300}, progress);
  EXPECT_EQ(last, 1.0);
  EXPECT_GE(calls, 50u);
  std::atomic<bool> stop{true};
  progress.cancel = &stop;
  EXPECT_THROW(farthest_point_sample_indices(c, {.count = 300}, progress), Cancelled);
}

TEST(SamplingFarthestPoint, SameResultForAnyThreadCount) {
  const PointCloud c = cloud_with_nans(100000, 4);
  set_thread_limit(1);
  const auto one = farthest_point_sample_indices(c, {.count = 40});
  set_thread_limit(0);
  const auto all = farthest_point_sample_indices(c, {.count = 40});
  EXPECT_EQ(one, all);
}

TEST(SamplingEveryNth, KeepsRegularIndicesSkippingNan) {
  const PointCloud c = cloud_with_nans(1000, 5);
  for (const EveryNthOptions o :
       {EveryNthOptions{.n = 1}, EveryNthOptions{.n = 7, .offset = 3}, EveryNthOptions{.n = 2000},
        EveryNthOptions{.n = 3, .offset = 5000}, EveryNthOptions{.n = SIZE_MAX, .offset = 10}}) {
    std::vector<std::size_t> want;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (i >= o.offset && (i - o.offset) % o.n == 0 && c.points[i].allFinite()) want.push_back(i);
    }
    EXPECT_EQ(every_nth_indices(c, o), want) << o.n << " " << o.offset;
    EXPECT_TRUE(every_nth(c, o).identical_to(c.select(want)));
  }
  try {
    every_nth(c, {.n = 0});
    ADD_FAILURE() << "no throw";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.option(), "n");
  }
}
