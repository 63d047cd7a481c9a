// Statistical and radius outlier removal against O(n^2) references written from PCL's definition,
// and against PCL 1.13's own answer on a real scan (tests/fixtures/pcl_outlier_reference.txt).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/filters/outliers.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "cloudforge/search/kdtree.hpp"
#include "support/shapes.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

using test::planted_cloud;  // a noisy sphere shell with planted outliers, duplicates and NaNs

// For every point, the squared distances to every other finite point, ascending (empty for a
// non-finite point). O(n^2 log n).
std::vector<std::vector<float>> distances_to_others(const PointCloud& c) {
  std::vector<std::vector<float>> all(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!is_finite(c.points[i])) continue;
    for (std::size_t j = 0; j < c.size(); ++j) {
      if (j != i && is_finite(c.points[j])) {
        all[i].push_back(squared_distance(c.points[j], c.points[i]));
      }
    }
    std::sort(all[i].begin(), all[i].end());
  }
  return all;
}

struct Reference {
  std::vector<float> mean_distance;
  double threshold = 0;
  std::vector<std::size_t> kept, removed;
};

// PCL's StatisticalOutlierRemoval written out directly over all pairs.
Reference brute_force_sor(const PointCloud& c, const std::vector<std::vector<float>>& all,
                          std::size_t k, double std_mul) {
  Reference r;
  r.mean_distance.assign(c.size(), kNaN);
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!is_finite(c.points[i])) continue;
    const std::vector<float>& d = all[i];
    const std::size_t use = std::min(k, d.size());
    if (use == 0) continue;
    double sum = 0;
    for (std::size_t j = 0; j < use; ++j) sum += std::sqrt(double(d[j]));
    r.mean_distance[i] = static_cast<float>(sum / double(use));
  }
  double sum = 0, sq = 0, n = 0;
  for (float d : r.mean_distance) {
    if (std::isnan(d)) continue;
    sum += d;
    sq += d * d;
    n += 1;
  }
  r.threshold = sum / n + std_mul * std::sqrt((sq - sum * sum / n) / (n - 1));
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!is_finite(c.points[i])) continue;
    (double(r.mean_distance[i]) > r.threshold ? r.removed : r.kept).push_back(i);
  }
  return r;
}

Reference brute_force_ror(const PointCloud& c, const std::vector<std::vector<float>>& all,
                          double radius, std::size_t min_neighbors) {
  Reference r;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!is_finite(c.points[i])) continue;
    std::size_t inside = 0;
    for (float d : all[i]) inside += double(d) <= radius * radius ? 1 : 0;
    (inside >= min_neighbors ? r.kept : r.removed).push_back(i);
  }
  return r;
}

bool bitwise_equal(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

}  // namespace

TEST(StatisticalOutlierRemoval, MatchesBruteForceExactly) {
  std::vector<std::size_t> planted;
  const PointCloud cloud = planted_cloud(3000, 21, &planted);
  const auto all = distances_to_others(cloud);
  for (const auto& [k, std_mul] : {std::pair<std::size_t, double>{50, 1.0}, {8, 0.5}, {1, 2.0}}) {
    const Reference ref = brute_force_sor(cloud, all, k, std_mul);
    const StatisticalOutlierOptions opt{.k = k, .std_ratio = std_mul};
    const NeighborDistanceStats stats = mean_neighbor_distances(cloud, opt);
    EXPECT_TRUE(bitwise_equal(stats.mean_distance, ref.mean_distance)) << "k=" << k;
    EXPECT_EQ(stats.threshold, ref.threshold) << "k=" << k;
    EXPECT_EQ(statistical_outlier_removal_indices(cloud, opt), ref.kept) << "k=" << k;
    auto removed_opt = opt;
    removed_opt.return_removed = true;
    EXPECT_EQ(statistical_outlier_removal_indices(cloud, removed_opt), ref.removed) << "k=" << k;
  }
  // Every planted point is an outlier for the default options.
  const auto removed = statistical_outlier_removal_indices(cloud, {.return_removed = true});
  for (std::size_t p : planted) {
    EXPECT_TRUE(std::binary_search(removed.begin(), removed.end(), p)) << p;
  }
}

TEST(StatisticalOutlierRemoval, UsesTheAvailableNeighboursWhenKExceedsTheCloud) {
  const PointCloud cloud = planted_cloud(40, 3, nullptr);
  const Reference ref = brute_force_sor(cloud, distances_to_others(cloud), 100, 1.0);
  EXPECT_EQ(statistical_outlier_removal_indices(cloud, {.k = 100}), ref.kept);
}

TEST(StatisticalOutlierRemoval, EmptySingleAndNonFiniteClouds) {
  PointCloud empty;
  EXPECT_TRUE(statistical_outlier_removal_indices(empty).empty());
  EXPECT_TRUE(statistical_outlier_removal(empty).empty());
  PointCloud one;
  one.points = {Eigen::Vector3f(1, 2, 3)};
  EXPECT_EQ(statistical_outlier_removal_indices(one), std::vector<std::size_t>{0});
  EXPECT_TRUE(statistical_outlier_removal_indices(one, {.return_removed = true}).empty());
  PointCloud nans;
  nans.points.assign(5, Eigen::Vector3f::Constant(kNaN));
  nans.points[3] = Eigen::Vector3f(0, 0, 0);
  EXPECT_EQ(statistical_outlier_removal_indices(nans), std::vector<std::size_t>{3});
  const NeighborDistanceStats stats = mean_neighbor_distances(nans);
  EXPECT_EQ(stats.valid, 0u);
  EXPECT_TRUE(std::isnan(stats.threshold));
}

TEST(StatisticalOutlierRemoval, NonFinitePointsAreNeitherKeptNorRemoved) {
  const PointCloud cloud = planted_cloud(2000, 5, nullptr);
  const auto kept = statistical_outlier_removal_indices(cloud);
  const auto removed = statistical_outlier_removal_indices(cloud, {.return_removed = true});
  EXPECT_EQ(kept.size() + removed.size(), count_finite(cloud));
  for (std::size_t i : kept) EXPECT_TRUE(is_finite(cloud.points[i]));
  for (std::size_t i : removed) EXPECT_TRUE(is_finite(cloud.points[i]));
}

TEST(StatisticalOutlierRemoval, CloudVariantsCarryEveryAttribute) {
  PointCloud cloud = planted_cloud(1500, 8, nullptr);
  const auto kept = statistical_outlier_removal_indices(cloud);
  EXPECT_TRUE(statistical_outlier_removal(cloud).identical_to(cloud.select(kept)));
  // keep_organized: layout and attributes kept, the points not returned made NaN.
  cloud.width = 50;
  cloud.height = 30;
  const PointCloud same_layout = statistical_outlier_removal(cloud, {.keep_organized = true});
  ASSERT_EQ(same_layout.size(), cloud.size());
  EXPECT_EQ(same_layout.width, 50u);
  EXPECT_EQ(same_layout.height, 30u);
  EXPECT_EQ(same_layout.colors, cloud.colors);
  EXPECT_EQ(same_layout.extra, cloud.extra);
  std::size_t j = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const bool is_kept = j < kept.size() && kept[j] == i;
    j += is_kept ? 1 : 0;
    EXPECT_EQ(is_finite(same_layout.points[i]), is_kept) << i;
    if (is_kept) {
      EXPECT_EQ(same_layout.points[i], cloud.points[i]);
    }
  }
}

TEST(StatisticalOutlierRemoval, DoesNotDependOnStorageOrderOrThreadCount) {
  const PointCloud cloud = planted_cloud(20000, 9, nullptr);
  set_thread_limit(1);
  const NeighborDistanceStats one = mean_neighbor_distances(cloud);
  const PointCloud filtered_one = statistical_outlier_removal(cloud);
  set_thread_limit(0);
  const NeighborDistanceStats all = mean_neighbor_distances(cloud);
  EXPECT_TRUE(bitwise_equal(one.mean_distance, all.mean_distance));
  EXPECT_EQ(one.threshold, all.threshold);
  EXPECT_TRUE(filtered_one.identical_to(statistical_outlier_removal(cloud)));

  // The same points stored in another order get the same distances.
  std::vector<std::size_t> perm(cloud.size());
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), std::mt19937(4));
  const NeighborDistanceStats shuffled = mean_neighbor_distances(cloud.select(perm));
  for (std::size_t i = 0; i < perm.size(); ++i) {
    const float a = shuffled.mean_distance[i], b = all.mean_distance[perm[i]];
    ASSERT_TRUE(a == b || (std::isnan(a) && std::isnan(b))) << i;
  }
}

TEST(StatisticalOutlierRemoval, RejectsBadOptions) {
  const PointCloud cloud = planted_cloud(10, 1, nullptr);
  EXPECT_THROW(statistical_outlier_removal_indices(cloud, {.k = 0}), InvalidArgument);
  EXPECT_THROW(statistical_outlier_removal_indices(cloud, {.std_ratio = std::nan("")}),
               InvalidArgument);
}

TEST(RadiusOutlierRemoval, MatchesBruteForceExactly) {
  std::vector<std::size_t> planted;
  const PointCloud cloud = planted_cloud(3000, 31, &planted);
  const auto all = distances_to_others(cloud);
  for (const auto& [radius, min] :
       {std::pair<double, std::size_t>{0.1, 5}, {0.05, 1}, {0.2, 40}, {0.08, 0}}) {
    const Reference ref = brute_force_ror(cloud, all, radius, min);
    const RadiusOutlierOptions opt{.radius = radius, .min_neighbors = min};
    EXPECT_EQ(radius_outlier_removal_indices(cloud, opt), ref.kept) << radius << " " << min;
    auto removed_opt = opt;
    removed_opt.return_removed = true;
    EXPECT_EQ(radius_outlier_removal_indices(cloud, removed_opt), ref.removed)
        << radius << " " << min;
  }
  const auto removed = radius_outlier_removal_indices(
      cloud, {.radius = 0.1, .min_neighbors = 3, .return_removed = true});
  for (std::size_t p : planted) {
    EXPECT_TRUE(std::binary_search(removed.begin(), removed.end(), p)) << p;
  }
}

TEST(RadiusOutlierRemoval, CountsNeighboursAtExactlyTheRadiusButNotThePointItself) {
  PointCloud line;
  for (int i = 0; i < 4; ++i) line.points.emplace_back(0.25f * float(i), 0.0f, 0.0f);
  // Distances are exact in binary: the ends have one neighbour at 0.25, the middle two have two.
  EXPECT_EQ(radius_outlier_removal_indices(line, {.radius = 0.25, .min_neighbors = 2}),
            (std::vector<std::size_t>{1, 2}));
  EXPECT_EQ(radius_outlier_removal_indices(line, {.radius = 0.25, .min_neighbors = 1}),
            (std::vector<std::size_t>{0, 1, 2, 3}));
  EXPECT_TRUE(radius_outlier_removal_indices(line, {.radius = 0.2499, .min_neighbors = 1}).empty());
}

TEST(RadiusOutlierRemoval, EmptySingleAndNonFiniteClouds) {
  PointCloud empty;
  EXPECT_TRUE(radius_outlier_removal_indices(empty, {.radius = 1}).empty());
  PointCloud one;
  one.points = {Eigen::Vector3f(1, 2, 3), Eigen::Vector3f::Constant(kNaN)};
  EXPECT_TRUE(radius_outlier_removal_indices(one, {.radius = 1, .min_neighbors = 1}).empty());
  EXPECT_EQ(radius_outlier_removal_indices(
                one, {.radius = 1, .min_neighbors = 1, .return_removed = true}),
            std::vector<std::size_t>{0});
  EXPECT_EQ(radius_outlier_removal_indices(one, {.radius = 1, .min_neighbors = 0}),
            std::vector<std::size_t>{0});
  EXPECT_TRUE(radius_outlier_removal(one, {.radius = 1, .min_neighbors = 1}).empty());
}

TEST(RadiusOutlierRemoval, KeepOrganizedAndThreadCounts) {
  PointCloud cloud = planted_cloud(20000, 12, nullptr);
  cloud.width = 200;
  cloud.height = 100;
  const RadiusOutlierOptions opt{.radius = 0.03, .min_neighbors = 4, .keep_organized = true};
  set_thread_limit(1);
  const PointCloud one = radius_outlier_removal(cloud, opt);
  set_thread_limit(0);
  const PointCloud all = radius_outlier_removal(cloud, opt);
  EXPECT_TRUE(one.identical_to(all));
  EXPECT_EQ(all.width, 200u);
  EXPECT_EQ(all.height, 100u);
  EXPECT_EQ(count_finite(all), radius_outlier_removal_indices(cloud, opt).size());
  EXPECT_LT(count_finite(all), count_finite(cloud));
}

// Counts beyond the cloud (up to SIZE_MAX) mean "all the others", never a wrapped k + 1.
TEST(OutlierRemoval, CountsBeyondTheCloudMeanAllTheOthers) {
  const PointCloud cloud = planted_cloud(200, 3, nullptr);
  EXPECT_TRUE(
      radius_outlier_removal_indices(cloud, {.radius = 10, .min_neighbors = SIZE_MAX}).empty());
  EXPECT_EQ(statistical_outlier_removal_indices(cloud, {.k = SIZE_MAX}),
            statistical_outlier_removal_indices(cloud, {.k = 199}));
}

TEST(RadiusOutlierRemoval, RejectsBadOptions) {
  const PointCloud cloud = planted_cloud(10, 1, nullptr);
  EXPECT_THROW(radius_outlier_removal_indices(cloud, {.radius = 0}), InvalidArgument);
  EXPECT_THROW(radius_outlier_removal_indices(cloud, {.radius = -1}), InvalidArgument);
  EXPECT_THROW(radius_outlier_removal_indices(cloud, {.radius = INFINITY}), InvalidArgument);
}

namespace {

// The lines pcl_outliers prints for an index set (count, sum, sum of squares, first and last 50).
std::vector<std::string> describe(const std::string& name, const std::vector<std::size_t>& ids) {
  std::uint64_t sum = 0, sumsq = 0;
  for (std::size_t i : ids) sum += i, sumsq += std::uint64_t(i) * i;
  std::ostringstream first, last;
  first << name << "_first";
  for (std::size_t i = 0; i < ids.size() && i < 50; ++i) first << ' ' << ids[i];
  last << name << "_last";
  for (std::size_t i = ids.size() > 50 ? ids.size() - 50 : 0; i < ids.size(); ++i) {
    last << ' ' << ids[i];
  }
  return {name + "_count " + std::to_string(ids.size()), name + "_sum " + std::to_string(sum),
          name + "_sumsq " + std::to_string(sumsq), first.str(), last.str()};
}

// The fixture's cases: "sor K STD" / "ror RADIUS MIN" -> the lines that follow.
std::map<std::string, std::map<std::string, std::string>> read_reference(const std::string& path) {
  std::ifstream in(path);
  std::map<std::string, std::map<std::string, std::string>> cases;
  std::string line, current = "header";
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (line.rfind("case ", 0) == 0) {
      current = line.substr(5);
      continue;
    }
    const std::size_t space = line.find(' ');
    cases[current][line.substr(0, space)] = line;
  }
  return cases;
}

}  // namespace

TEST(OutlierRemovalRealData, MatchesPclOnTableScene) {
  CLOUDFORGE_REQUIRE_DATA(path, "clouds/table_scene_mug_stereo_textured.pcd");
  const PointCloud cloud = read_pcd(path);
  const auto cases =
      read_reference(std::string(CLOUDFORGE_FIXTURES_DIR) + "/pcl_outlier_reference.txt");
  ASSERT_GE(cases.size(), 3u);
  EXPECT_EQ(cases.at("header").at("finite"), "finite " + std::to_string(count_finite(cloud)));
  std::size_t checked = 0;
  for (const auto& [name, lines] : cases) {
    if (name == "header") continue;
    std::istringstream words(name);
    std::string what;
    double a = 0, b = 0;
    words >> what >> a >> b;
    const std::vector<std::size_t> kept =
        what == "sor"
            ? statistical_outlier_removal_indices(cloud, {.k = std::size_t(a), .std_ratio = b})
            : radius_outlier_removal_indices(cloud, {.radius = a, .min_neighbors = std::size_t(b)});
    // Removed = the other finite points (return_removed itself is checked against brute force).
    std::vector<std::size_t> removed;
    for (std::size_t i = 0, j = 0; i < cloud.size(); ++i) {
      if (j < kept.size() && kept[j] == i) {
        ++j;
      } else if (is_finite(cloud.points[i])) {
        removed.push_back(i);
      }
    }
    using Set = std::pair<const char*, const std::vector<std::size_t>*>;
    for (const auto& [set, ids] : {Set{"kept", &kept}, Set{"removed", &removed}}) {
      for (const std::string& expected : describe(set, *ids)) {
        const std::string key = expected.substr(0, expected.find(' '));
        EXPECT_EQ(expected, lines.at(key)) << name;
      }
    }
    ++checked;
  }
  EXPECT_EQ(checked, cases.size() - 1);
}
