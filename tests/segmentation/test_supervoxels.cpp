// Supervoxels on scenes with known answers: two planes of different colours meeting at a right
// angle (no supervoxel crosses the crease), a flat plane of known area (about area / seed^2
// supervoxels), adjacency against brute force, thread-count independence, bad options, and the
// tabletop scene from CLOUDFORGE_DATA against PCL's count.
#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/search/voxel_hash.hpp"
#include "cloudforge/segmentation/supervoxels.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

constexpr Rgb8 kRed{200, 30, 30};
constexpr Rgb8 kBlue{30, 30, 200};

// A jittered grid of `step` metres over [x0, x0 + w) x [y0, y0 + h) at z = z0, appended.
void add_floor(PointCloud& cloud, float x0, float y0, float w, float h, float z0, float step,
               Rgb8 colour, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> jitter(-0.4f * step, 0.4f * step);
  for (float x = x0 + step / 2; x < x0 + w; x += step) {
    for (float y = y0 + step / 2; y < y0 + h; y += step) {
      cloud.points.emplace_back(x + jitter(rng), y + jitter(rng), z0);
      cloud.colors.push_back(colour);
    }
  }
}

// Floor z = 0 (red, x in (0, 0.6]) and wall x = 0 (blue, z in (0, 0.6]), both y in [0, 0.6),
// 4 mm apart: a crease along the y axis, seen from (1, 0.3, 1) (the sensor pose, which turns
// the estimated normals). Point i is on the wall when is_wall(cloud, i).
PointCloud crease() {
  PointCloud cloud;
  add_floor(cloud, 0, 0, 0.6f, 0.6f, 0, 0.004f, kRed, 1);
  const std::size_t floor = cloud.size();
  add_floor(cloud, 0, 0, 0.6f, 0.6f, 0, 0.004f, kBlue, 2);
  for (std::size_t i = floor; i < cloud.size(); ++i) {
    const Eigen::Vector3f p = cloud.points[i];
    cloud.points[i] = Eigen::Vector3f(0, p.y(), p.x());  // the copy turned up into x = 0
  }
  cloud.set_unorganized();
  cloud.sensor_pose.translation() = Eigen::Vector3f(1, 0.3f, 1);
  return cloud;
}

bool is_wall(const PointCloud& cloud, std::size_t i) {
  return cloud.colors[i] == kBlue;
}

class SupervoxelCrease : public ::testing::TestWithParam<std::size_t> {};

TEST_P(SupervoxelCrease, NoSupervoxelStraddlesIt) {
  const PointCloud cloud = crease();
  const Supervoxels sv = estimate_supervoxels(cloud, {.refinement_iterations = GetParam()});
  ASSERT_GT(sv.size(), 40u);  // 2 x 0.36 m^2 / 0.1^2 = 72 seed cells
  // The voxels along the crease (x and z below 8 mm) hold points of both planes; the others
  // each lie on one plane, and their supervoxels must not cross.
  const auto on_crease = [&](std::size_t i) {
    return cloud.points[i].x() < 0.008f && cloud.points[i].z() < 0.008f;
  };
  std::size_t minority_total = 0, counted = 0;
  for (std::size_t s = 0; s < sv.size(); ++s) {
    std::size_t wall = 0, size = 0;
    for (const std::size_t i : sv.clusters.indices[s]) {
      if (on_crease(i)) continue;
      wall += is_wall(cloud, i);
      ++size;
    }
    const std::size_t minority = std::min(wall, size - wall);
    minority_total += minority;
    counted += size;
    EXPECT_LE(minority, size / 50) << "supervoxel " << s << ": " << wall << " of " << size;
    // Its colour and normal are its plane's.
    const bool on_wall = 2 * wall > size;
    const Rgb8 expected = on_wall ? kBlue : kRed;
    EXPECT_NEAR(sv.colors[s].r, expected.r, 12) << "supervoxel " << s;
    EXPECT_NEAR(sv.colors[s].b, expected.b, 12) << "supervoxel " << s;
    // Facing the sensor: up from the floor, out of the wall.
    EXPECT_GT(on_wall ? sv.normals[s].x() : sv.normals[s].z(), 0.95f) << s;
  }
  EXPECT_LE(minority_total, counted / 500);  // 0 when measured
}

INSTANTIATE_TEST_SUITE_P(Supervoxels, SupervoxelCrease, ::testing::Values(0u, 2u));

TEST(Supervoxels, FlatPlaneGivesAboutAreaOverSeedSquared) {
  // 3 m x 3 m at voxel 0.02, seed 0.2: 225 cells' worth. On the seed grid exactly 225; started
  // 3 cm into a cell, 16 x 16 = 256 cells are occupied (slivers along two edges, each seeded as
  // in PCL): expect 225 .. 256 + 5%.
  const SupervoxelOptions options{.voxel_resolution = 0.02, .seed_resolution = 0.2};
  PointCloud aligned;
  add_floor(aligned, 0, 0, 3, 3, 0.05f, 0.01f, kRed, 3);
  aligned.set_unorganized();
  EXPECT_EQ(estimate_supervoxels(aligned, options).size(), 225u);

  PointCloud cloud;
  add_floor(cloud, 0.03f, 0.03f, 3, 3, 0.05f, 0.01f, kRed, 3);
  cloud.set_unorganized();
  const Supervoxels sv = estimate_supervoxels(cloud, options);
  EXPECT_GE(sv.size(), 225u);
  EXPECT_LE(sv.size(), 269u);
  EXPECT_EQ(sv.unseeded_supervoxels, 0u);
  for (std::size_t s = 0; s < sv.size(); ++s) {
    EXPECT_NEAR(sv.centroids[s].z(), 0.05f, 1e-5f);
    EXPECT_GT(std::abs(sv.normals[s].z()), 0.999f);
    // Compact: no supervoxel much larger than a seed cell (0.04 m^2 = 400 points).
    EXPECT_LT(sv.clusters.indices[s].size(), 1200u) << s;
  }
}

TEST(Supervoxels, EveryFinitePointIsLabelled) {
  PointCloud cloud = crease();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cloud.points[5] = Eigen::Vector3f(nan, 0, 0);
  cloud.points[700] = Eigen::Vector3f(0, 0, std::numeric_limits<float>::infinity());
  // Three points far away: too few voxels for a seed, reached by none.
  for (int k = 0; k < 3; ++k) {
    cloud.points.emplace_back(5.0f + 0.002f * static_cast<float>(k), 5, 5);
    cloud.colors.push_back(kRed);
  }
  const Supervoxels all = add_supervoxels(cloud);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    EXPECT_EQ(all.clusters.labels[i] < 0, i == 5 || i == 700) << i;
  }
  EXPECT_EQ(all.unseeded_supervoxels, 1u);
  EXPECT_EQ(all.clusters.indices.back().size(), 3u);  // the far group is the last, alone
  const Attribute* field = cloud.extra.find("supervoxel_id");
  ASSERT_NE(field, nullptr);
  EXPECT_EQ(field->as<std::int32_t>()[5], -1);
  EXPECT_EQ(field->as<std::int32_t>()[6], all.clusters.labels[6]);

  const Supervoxels pcl_rule = estimate_supervoxels(cloud, {.label_every_voxel = false});
  EXPECT_EQ(pcl_rule.size() + 1, all.size());
  EXPECT_EQ(pcl_rule.clusters.labels.back(), -1);
}

TEST(Supervoxels, AdjacencyIsExactlyTheTouchingPairs) {
  const PointCloud cloud = crease();
  const Supervoxels sv = estimate_supervoxels(cloud);
  for (std::size_t k = 0; k < sv.adjacency.size(); ++k) {
    EXPECT_LT(sv.adjacency[k].first, sv.adjacency[k].second);
    if (k > 0) {
      EXPECT_LT(sv.adjacency[k - 1], sv.adjacency[k]);
    }
  }
  // Brute force: labels per voxel, pairs across 26-neighbouring voxels (and within one).
  std::map<VoxelKey, std::set<std::int32_t>> voxels;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    voxels[voxel_key(cloud.points[i], 0.008f)].insert(sv.clusters.labels[i]);
  }
  std::set<std::pair<std::int32_t, std::int32_t>> touching;
  for (const auto& [key, labels] : voxels) {
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const auto other = voxels.find({key.x + dx, key.y + dy, key.z + dz});
          if (other == voxels.end()) continue;
          for (const std::int32_t a : labels) {
            for (const std::int32_t b : other->second) {
              if (a < b) touching.insert({a, b});
            }
          }
        }
      }
    }
  }
  const std::set<std::pair<std::int32_t, std::int32_t>> listed(sv.adjacency.begin(),
                                                               sv.adjacency.end());
  EXPECT_EQ(listed, touching);
  // Each supervoxel of the two 0.6 m planes has neighbours, and not dozens.
  std::vector<int> degree(sv.size(), 0);
  for (const auto& [a, b] : sv.adjacency) ++degree[a], ++degree[b];
  for (std::size_t s = 0; s < sv.size(); ++s) {
    EXPECT_GE(degree[s], 2) << s;
    EXPECT_LE(degree[s], 14) << s;
  }
}

TEST(Supervoxels, SameResultOnOneThreadAndMany) {
  PointCloud cloud = crease();
  cloud.colors.clear();  // normals and distance only: the estimated normals decide
  set_thread_limit(1);
  const Supervoxels one = estimate_supervoxels(cloud, {.refinement_iterations = 1});
  set_thread_limit(0);
  const Supervoxels many = estimate_supervoxels(cloud, {.refinement_iterations = 1});
  EXPECT_GT(one.size(), 40u);
  EXPECT_EQ(one.clusters.labels, many.clusters.labels);
  EXPECT_EQ(one.centroids, many.centroids);
  EXPECT_EQ(one.normals, many.normals);
  EXPECT_EQ(one.adjacency, many.adjacency);
  EXPECT_TRUE(one.colors.empty());
}

TEST(Supervoxels, CloudNormalsAreUsedWhenPresent) {
  PointCloud cloud;
  add_floor(cloud, 0, 0, 0.5f, 0.5f, 0, 0.004f, kRed, 4);
  const Eigen::Vector3f tilted = Eigen::Vector3f(1, 0, 1).normalized();
  cloud.normals.assign(cloud.size(), tilted);
  cloud.set_unorganized();
  const Supervoxels sv = estimate_supervoxels(cloud, {.refinement_iterations = 2});
  ASSERT_GT(sv.size(), 0u);
  for (const Eigen::Vector3f& n : sv.normals) EXPECT_GT(n.dot(tilted), 0.9999f);
}

TEST(Supervoxels, BadOptionsNameTheOption) {
  const PointCloud cloud = crease();
  const auto option_of = [&](const SupervoxelOptions& o, const PointCloud& c) {
    try {
      estimate_supervoxels(c, o);
    } catch (const InvalidArgument& e) {
      return e.option();
    }
    return std::string("none");
  };
  const double nan = std::nan("");
  EXPECT_EQ(option_of({.voxel_resolution = 0}, cloud), "voxel_resolution");
  EXPECT_EQ(option_of({.voxel_resolution = nan}, cloud), "voxel_resolution");
  EXPECT_EQ(option_of({.voxel_resolution = 1e-30}, cloud), "voxel_resolution");
  EXPECT_EQ(option_of({.seed_resolution = -1}, cloud), "seed_resolution");
  EXPECT_EQ(option_of({.seed_resolution = INFINITY}, cloud), "seed_resolution");
  EXPECT_EQ(option_of({.voxel_resolution = 0.1, .seed_resolution = 0.05}, cloud),
            "seed_resolution");
  EXPECT_EQ(option_of({.color_importance = -0.1}, cloud), "color_importance");
  EXPECT_EQ(option_of({.spatial_importance = nan}, cloud), "spatial_importance");
  EXPECT_EQ(option_of({.normal_importance = INFINITY}, cloud), "normal_importance");
  EXPECT_EQ(
      option_of({.color_importance = 0, .spatial_importance = 0, .normal_importance = 0}, cloud),
      "spatial_importance");
  EXPECT_EQ(option_of({.refinement_iterations = 101}, cloud), "refinement_iterations");
  EXPECT_EQ(option_of({}, PointCloud{}), "cloud");
  PointCloud short_colors = cloud;
  short_colors.colors.pop_back();
  EXPECT_EQ(option_of({}, short_colors), "colors");
}

TEST(Supervoxels, CancelStops) {
  const std::atomic<bool> cancel{true};
  EXPECT_THROW(estimate_supervoxels(crease(), {}, {.cancel = &cancel}), Cancelled);
}

// PCL 1.13 SupervoxelClustering on the same file and parameters (voxel 0.008, seed 0.1, colour
// 0.2, spatial 0.4, normal 1.0, no camera transform): `pcl_supervoxels FILE 1 0.008 0.1 0.2 0.4
// 1.0` (bench/peers/pcl_supervoxels.cpp).
constexpr std::size_t kPclSupervoxelsMilk = 413;

TEST(Supervoxels, TabletopSceneLabelsEveryFinitePointNearPclsCount) {
  CLOUDFORGE_REQUIRE_DATA(path, "clouds/milk_cartoon_all_small_clorox.pcd");
  const PointCloud cloud = read_point_cloud(path);
  const Supervoxels sv = estimate_supervoxels(cloud);
  std::size_t finite = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    finite += cloud.points[i].allFinite();
    EXPECT_EQ(sv.clusters.labels[i] >= 0, cloud.points[i].allFinite()) << i;
  }
  std::size_t labelled = 0;
  for (const auto& list : sv.clusters.indices) labelled += list.size();
  EXPECT_EQ(labelled, finite);
  EXPECT_GE(sv.size() * 2, kPclSupervoxelsMilk);
  EXPECT_LE(sv.size(), kPclSupervoxelsMilk * 2);
}

}  // namespace
}  // namespace cloudforge
