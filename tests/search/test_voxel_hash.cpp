// The voxel hash grid against a std::map of keys built point by point, and its radius search
// against brute force, over every sort path (small, packed, wide and huge key ranges).
#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/search/voxel_hash.hpp"
#include "support/shapes.hpp"

using namespace cloudforge;

namespace {

// Uniform points, by default with a NaN y in every 97th.
std::vector<Eigen::Vector3f> random_points(std::size_t n, std::uint32_t seed, float extent,
                                           float offset = 0, std::size_t nan_every = 97) {
  return test::uniform_points(n, seed, extent, offset, nan_every);
}

using Reference = std::map<VoxelKey, std::vector<std::uint32_t>>;

Reference brute_force(const std::vector<Eigen::Vector3f>& pts, const VoxelLattice& lattice) {
  Reference ref;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!pts[i].allFinite()) continue;
    ref[voxel_key(pts[i], lattice)].push_back(static_cast<std::uint32_t>(i));
  }
  return ref;
}

void expect_matches(const VoxelHashGrid& grid, const Reference& ref) {
  ASSERT_EQ(grid.voxel_count(), ref.size());
  std::size_t v = 0, points = 0;
  for (const auto& [key, ids] : ref) {
    ASSERT_EQ(grid.key(v), key) << "voxel " << v;
    const auto got = grid.points_of(v);
    ASSERT_EQ(std::vector<std::uint32_t>(got.begin(), got.end()), ids) << "voxel " << v;
    points += ids.size();
    ++v;
  }
  EXPECT_EQ(grid.point_count(), points);
}

std::vector<Neighbor> brute_radius(const std::vector<Eigen::Vector3f>& pts,
                                   const Eigen::Vector3f& q, float r) {
  std::vector<Neighbor> out;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!pts[i].allFinite()) continue;
    const float d = squared_distance(pts[i], q);
    if (d <= r * r) out.push_back({static_cast<std::uint32_t>(i), d});
  }
  std::sort(out.begin(), out.end(), [](const Neighbor& a, const Neighbor& b) {
    return a.squared_distance != b.squared_distance ? a.squared_distance < b.squared_distance
                                                    : a.index < b.index;
  });
  return out;
}

}  // namespace

TEST(VoxelKey, FollowsTheDocumentedConvention) {
  // Voxel (i, j, k) covers [origin + i * size, origin + (i + 1) * size).
  EXPECT_EQ(voxel_key({0.25f, -0.25f, 0.0f}, 0.5f), (VoxelKey{0, -1, 0}));
  EXPECT_EQ(voxel_key({0.5f, -0.5f, 0.75f}, 0.5f), (VoxelKey{1, -1, 1}));
  EXPECT_EQ(voxel_key({0.5f, 0.5f, 0.5f}, 0.5f, {0.25f, 0.75f, 0.5f}), (VoxelKey{0, -1, 0}));
  // Huge coordinates with a tiny voxel: far beyond int32, exact in 64 bits.
  EXPECT_EQ(voxel_key({1e7f, -1e7f, 0.0f}, 0.0009765625f).x, 10240000000LL);
  EXPECT_EQ(voxel_key({1e7f, -1e7f, 0.0f}, 0.0009765625f).y, -10240000000LL);
  // PCL's rule is floor(p * (1.0f / size)) rounded to float; it is the lattice without origin.
  const VoxelLattice pcl{0.01f, std::nullopt};
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  std::size_t differ = 0;
  for (int i = 0; i < 200000; ++i) {
    const Eigen::Vector3f p(u(rng), u(rng), u(rng));
    const VoxelKey k = pcl_voxel_key(p, 0.01f);
    const float inv = 1.0f / 0.01f;
    ASSERT_EQ(k.x, static_cast<std::int64_t>(std::floor(p.x() * inv)));
    ASSERT_EQ(voxel_key(p, pcl), k);
    differ += k != voxel_key(p, 0.01f) ? 1 : 0;
  }
  EXPECT_LT(differ, 2000u);  // only points within float rounding of a boundary
}

TEST(VoxelKey, RejectsBadInput) {
  for (const float size : {0.0f, -1.0f, std::nanf(""), INFINITY}) {
    try {
      voxel_key({1, 2, 3}, size);
      ADD_FAILURE() << "no throw for voxel_size " << size;
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(e.option(), "voxel_size");
    }
  }
  EXPECT_THROW(voxel_key({std::nanf(""), 0, 0}, 1.0f), InvalidArgument);
  EXPECT_THROW(voxel_key({1, 2, 3}, 1.0f, {std::nanf(""), 0, 0}), InvalidArgument);
  // A key beyond 2^62 is refused instead of wrapping.
  EXPECT_THROW(voxel_key({3e38f, 0, 0}, 1e-30f), InvalidArgument);
  EXPECT_THROW(pcl_voxel_key({3e38f, 0, 0}, 1e-30f), InvalidArgument);
  const std::vector<Eigen::Vector3f> far{{3e38f, 0, 0}, {-3e38f, 0, 0}};
  EXPECT_THROW((VoxelHashGrid(far, VoxelLattice{1e-30f, Eigen::Vector3f::Zero()})),
               InvalidArgument);
}

TEST(VoxelHashGrid, MatchesBruteForceOnEverySortPath) {
  struct Case {
    std::size_t n;
    float extent, offset, size;
  };
  // Small (stable_sort), packed 64-bit words, 16-byte items (key + index > 64 bits) and boxes of
  // more than 2^64 voxels (full keys), with 1e7 m offsets where PCL's 32-bit index overflows.
  for (const Case c : {Case{3000, 1.0f, 0, 0.1f}, Case{60000, 10.0f, 0, 0.25f},
                       Case{60000, 300.0f, 0, 0.001f}, Case{60000, 100.0f, 1e7f, 0.001f},
                       Case{60000, 100.0f, 1e7f, 1e-6f}, Case{60000, 5e6f, 1e7f, 0.001f}}) {
    const auto pts = random_points(c.n, 11, c.extent, c.offset);
    for (const auto& lattice : {VoxelLattice{c.size, std::nullopt},
                                VoxelLattice{c.size, Eigen::Vector3f(0.3f, -0.7f, 0.1f) +
                                                         Eigen::Vector3f::Constant(c.offset)}}) {
      SCOPED_TRACE(testing::Message()
                   << "n " << c.n << " extent " << c.extent << " offset " << c.offset << " size "
                   << c.size << " origin " << lattice.origin.has_value());
      const VoxelHashGrid grid(pts, lattice);
      const Reference ref = brute_force(pts, lattice);
      expect_matches(grid, ref);
      // Lookups: present keys, and a key next to each that may be absent.
      std::size_t probes = 0;
      for (const auto& [key, ids] : ref) {
        if (++probes > 200) break;
        const auto found = grid.points_in(key);
        EXPECT_EQ(std::vector<std::uint32_t>(found.begin(), found.end()), ids);
        VoxelKey next = key;
        next.z += 1;
        const auto it = ref.find(next);
        EXPECT_EQ(grid.find(next).has_value(), it != ref.end());
        EXPECT_EQ(grid.points_in(next).size(), it == ref.end() ? 0 : it->second.size());
      }
    }
  }
}

TEST(VoxelHashGrid, ForEachVoxelVisitsKeysInOrder) {
  const auto pts = random_points(20000, 4, 3.0f);
  const VoxelHashGrid grid(pts, {0.5f, std::nullopt});
  std::vector<VoxelKey> seen;
  std::size_t points = 0;
  grid.for_each_voxel([&](const VoxelKey& k, std::span<const std::uint32_t> ids) {
    seen.push_back(k);
    points += ids.size();
    for (const std::uint32_t i : ids) ASSERT_EQ(voxel_key(pts[i], grid.lattice()), k);
  });
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  EXPECT_EQ(std::adjacent_find(seen.begin(), seen.end()), seen.end());
  EXPECT_EQ(points, grid.point_count());
}

TEST(VoxelHashGrid, EmptyAllNanAndSinglePoint) {
  const std::vector<Eigen::Vector3f> none;
  EXPECT_EQ(VoxelHashGrid(none, {}).voxel_count(), 0u);
  const std::vector<Eigen::Vector3f> nans(10, Eigen::Vector3f::Constant(std::nanf("")));
  const VoxelHashGrid all_nan(nans, {});
  EXPECT_EQ(all_nan.voxel_count(), 0u);
  std::vector<Neighbor> out{{1, 1}};
  all_nan.radius_search({0, 0, 0}, 1.0f, out);
  EXPECT_TRUE(out.empty());
  const std::vector<Eigen::Vector3f> one{{0.5f, 0.5f, 0.5f}};
  const VoxelHashGrid single(one, {0.1f, std::nullopt});
  ASSERT_EQ(single.voxel_count(), 1u);
  EXPECT_EQ(single.key(0), pcl_voxel_key(one[0], 0.1f));
  EXPECT_EQ(single.points_of(0).size(), 1u);
}

TEST(VoxelHashGrid, RadiusSearchMatchesBruteForce) {
  auto pts = random_points(30000, 8, 2.0f);
  // Grid-aligned duplicates and points exactly on voxel boundaries.
  for (std::size_t i = 0; i < 2000; ++i) {
    pts[i] = Eigen::Vector3f(static_cast<float>(i % 10), static_cast<float>((i / 10) % 10),
                             static_cast<float>(i / 100)) *
                 0.2f -
             Eigen::Vector3f::Constant(1);
  }
  const auto queries = random_points(300, 9, 2.5f, 0, 0);
  for (const auto& lattice : {VoxelLattice{0.2f, std::nullopt},
                              VoxelLattice{0.2f, Eigen::Vector3f(0.05f, 0.1f, -0.03f)}}) {
    const VoxelHashGrid grid(pts, lattice);
    std::vector<Neighbor> got;
    for (const float r : {0.05f, 0.19f, 0.2f, 0.45f}) {
      for (std::size_t q = 0; q < queries.size(); ++q) {
        // Queries off the grid, on the duplicated grid points, and far outside the cloud.
        const Eigen::Vector3f query =
            q % 3 == 0 ? pts[q] : (q % 7 == 0 ? queries[q] * 10 : queries[q]);
        grid.radius_search(query, r, got);
        ASSERT_EQ(got, brute_radius(pts, query, r)) << "radius " << r << " query " << q;
      }
    }
    EXPECT_THROW(grid.radius_search({0, 0, 0}, 0.0f, got), InvalidArgument);
    EXPECT_THROW(grid.radius_search({0, 0, 0}, std::nanf(""), got), InvalidArgument);
  }
}

TEST(VoxelHashGrid, SameResultForAnyThreadCount) {
  const auto pts = random_points(300000, 21, 50.0f);
  set_thread_limit(1);
  const VoxelHashGrid one(pts, {0.7f, std::nullopt});
  set_thread_limit(0);
  const VoxelHashGrid all(pts, {0.7f, std::nullopt});
  ASSERT_EQ(one.voxel_count(), all.voxel_count());
  EXPECT_TRUE(std::equal(one.keys().begin(), one.keys().end(), all.keys().begin()));
  EXPECT_TRUE(std::equal(one.order().begin(), one.order().end(), all.order().begin()));
  EXPECT_TRUE(std::equal(one.offsets().begin(), one.offsets().end(), all.offsets().begin()));
}
