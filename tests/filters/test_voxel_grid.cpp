// voxel_downsample against a brute-force std::map<key, accumulators> version, and its voxel counts
// against PCL's on real files (tests/fixtures/pcl_voxel_counts.txt).
#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/filters/voxel_grid.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "cloudforge/search/voxel_hash.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

namespace {

struct Accumulator {
  std::vector<std::size_t> ids;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
};

// The brute-force reference: points grouped by voxel_key in a std::map, in index order.
std::map<VoxelKey, Accumulator> reference_voxels(const PointCloud& c, const VoxelGridOptions& o) {
  const VoxelLattice lattice{o.voxel_size, o.origin};
  std::map<VoxelKey, Accumulator> voxels;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!c.points[i].allFinite()) continue;
    Accumulator& a = voxels[voxel_key(c.points[i], lattice)];
    a.ids.push_back(i);
    a.sum += c.points[i].cast<double>();
  }
  for (auto it = voxels.begin(); it != voxels.end();) {
    it = it->second.ids.size() < o.min_points_per_voxel ? voxels.erase(it) : std::next(it);
  }
  return voxels;
}

double mean_of(const std::vector<std::size_t>& ids, const std::function<double(std::size_t)>& v,
               bool skip_nan) {
  double s = 0;
  std::size_t n = 0;
  for (const std::size_t i : ids) {
    const double x = v(i);
    if (skip_nan && std::isnan(x)) continue;
    s += x;
    ++n;
  }
  return n ? s / static_cast<double>(n) : std::nan("");
}

void expect_matches_reference(const PointCloud& in, const VoxelGridOptions& o) {
  const PointCloud out = voxel_downsample(in, o);
  const auto ref = reference_voxels(in, o);
  ASSERT_EQ(out.size(), ref.size());
  EXPECT_EQ(out.height, 1u);
  EXPECT_EQ(out.width, out.size());
  EXPECT_EQ(out.has_normals(), in.has_normals());
  EXPECT_EQ(out.has_colors(), in.has_colors());
  EXPECT_EQ(out.has_intensity(), in.has_intensity());
  EXPECT_EQ(out.extra.size(), in.extra.size());
  std::size_t v = 0;
  for (const auto& [key, acc] : ref) {
    SCOPED_TRACE(testing::Message() << "voxel " << v);
    const auto& ids = acc.ids;
    const Eigen::Vector3d centroid = acc.sum / static_cast<double>(ids.size());
    const double scale = std::max(1.0, centroid.cwiseAbs().maxCoeff());
    ASSERT_LE((out.points[v].cast<double>() - centroid).cwiseAbs().maxCoeff(), 1e-5 * scale);
    if (in.has_normals()) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      for (const std::size_t i : ids) {
        if (in.normals[i].allFinite()) n += in.normals[i].cast<double>();
      }
      if (n.norm() > 1e-12) {
        ASSERT_LE((out.normals[v].cast<double>() - n.normalized()).norm(), 1e-6);
      } else {
        ASSERT_TRUE(std::isnan(out.normals[v].x()));
      }
    }
    if (in.has_colors()) {
      for (int ch = 0; ch < 3; ++ch) {
        const double m = mean_of(
            ids,
            [&](std::size_t i) {
              const Rgb8& c = in.colors[i];
              return static_cast<double>(ch == 0 ? c.r : ch == 1 ? c.g : c.b);
            },
            false);
        const Rgb8& got = out.colors[v];
        ASSERT_EQ(ch == 0   ? got.r
                  : ch == 1 ? got.g
                            : got.b,
                  std::floor(m + 0.5))
            << "channel " << ch;
      }
    }
    if (in.has_intensity()) {
      const double m = mean_of(
          ids, [&](std::size_t i) { return in.intensity[i]; }, true);
      if (std::isnan(m)) {
        ASSERT_TRUE(std::isnan(out.intensity[v]));
      } else {
        ASSERT_NEAR(out.intensity[v], m, 1e-5 * std::max(1.0, std::fabs(m)));
      }
    }
    for (const auto& e : in.extra) {
      const Attribute* got = out.extra.find(e.name);
      ASSERT_NE(got, nullptr) << e.name;
      ASSERT_EQ(got->type, e.attribute.type);
      ASSERT_EQ(got->count, e.attribute.count);
      for (std::size_t c = 0; c < e.attribute.count; ++c) {
        const double m = mean_of(
            ids, [&](std::size_t i) { return e.attribute.get(i, c); }, true);
        if (is_floating(e.attribute.type)) {
          ASSERT_NEAR(got->get(v, c), m, 1e-6 * std::max(1.0, std::fabs(m))) << e.name;
        } else {
          ASSERT_EQ(got->get(v, c), std::round(m)) << e.name;
        }
      }
    }
    ++v;
  }
}

// random_cloud with NaN points, NaN normals and NaN intensities sprinkled in.
PointCloud cloud_with_holes(std::size_t n, std::uint32_t seed) {
  PointCloud c = test::random_cloud(n, seed);
  const float nan = std::nanf("");
  for (std::size_t i = 3; i < n; i += 41) c.points[i] = Eigen::Vector3f(nan, 0, 0);
  for (std::size_t i = 5; i < n; i += 13) c.normals[i] = Eigen::Vector3f::Constant(nan);
  for (std::size_t i = 7; i < n; i += 11) c.intensity[i] = nan;
  return c;
}

}  // namespace

TEST(VoxelDownsample, CentroidsAndAttributesMatchBruteForce) {
  const PointCloud c = cloud_with_holes(30000, 1);
  expect_matches_reference(c, {.voxel_size = 2.0f});
  expect_matches_reference(c, {.voxel_size = 0.7f, .origin = Eigen::Vector3f(0.1f, -0.2f, 0.3f)});
  expect_matches_reference(c, {.voxel_size = 3.0f, .min_points_per_voxel = 60});
  // Very small voxels: mostly one point each (the average of one point is the point).
  expect_matches_reference(c, {.voxel_size = 0.05f});
}

TEST(VoxelDownsample, HugeCoordinatesNeverOverflow) {
  // 1e7 m offsets with 1 mm (and 1 um) voxels: PCL's 32-bit voxel index overflows here (it warns
  // and returns the input); 64-bit keys stay exact. Float points at 1e7 are 1 m apart, so many
  // coincide.
  PointCloud c = test::random_cloud(20000, 2);
  for (auto& p : c.points) p = p * 10.0f + Eigen::Vector3f(1e7f, -1e7f, 5e6f);
  for (const float size : {1e-3f, 1e-6f, 2.0f}) {
    expect_matches_reference(c, {.voxel_size = size});
    expect_matches_reference(c, {.voxel_size = size, .origin = Eigen::Vector3f(1e7f, -1e7f, 0)});
  }
  // A spread that no 64-bit key can hold is refused, naming the option.
  PointCloud far;
  far.points = {{-3e38f, 0, 0}, {3e38f, 0, 0}};
  try {
    voxel_downsample(far, {.voxel_size = 1e-30f});
    ADD_FAILURE() << "no throw";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.option(), "voxel_size");
  }
}

TEST(VoxelDownsample, EmptySinglePointAndAllNan) {
  const PointCloud empty;
  EXPECT_TRUE(voxel_downsample(empty).empty());
  EXPECT_TRUE(voxel_downsample_indices(empty).empty());
  const PointCloud one = test::random_cloud(1, 3);
  const PointCloud out = voxel_downsample(one, {.voxel_size = 0.5f});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out.points[0], one.points[0]);
  EXPECT_LE((out.normals[0] - one.normals[0]).norm(), 1e-6f);
  EXPECT_EQ(out.colors[0], one.colors[0]);
  EXPECT_EQ(out.intensity[0], one.intensity[0]);
  EXPECT_EQ(out.extra, one.extra);  // integer and floating extras: the mean of one value is it
  EXPECT_TRUE(voxel_downsample(one, {.mode = VoxelMode::NearestToCentroid}).identical_to(one));
  PointCloud nans = test::random_cloud(50, 4);
  for (auto& p : nans.points) p = Eigen::Vector3f::Constant(std::nanf(""));
  const PointCloud none = voxel_downsample(nans);
  EXPECT_TRUE(none.empty());
  EXPECT_TRUE(none.has_normals() == false && none.extra.size() == nans.extra.size());
}

TEST(VoxelDownsample, NanPointsAreIgnored) {
  const PointCloud clean = test::random_cloud(5000, 5);
  PointCloud holes = clean;
  holes.resize(7000);  // 2000 NaN points appended...
  // ...and moved in between the others, keeping the finite points' relative order.
  std::vector<std::size_t> mix;
  for (std::size_t i = 0; i < 5000; ++i) {
    mix.push_back(i);
    if (i % 5 < 2) mix.push_back(5000 + mix.size() % 2000);
  }
  while (mix.size() < 7000) mix.push_back(6999);
  holes = holes.select(mix);
  for (const VoxelMode mode : {VoxelMode::Centroid, VoxelMode::NearestToCentroid}) {
    const PointCloud a = voxel_downsample(clean, {.voxel_size = 1.5f, .mode = mode});
    const PointCloud b = voxel_downsample(holes, {.voxel_size = 1.5f, .mode = mode});
    EXPECT_TRUE(a.identical_to(b));
  }
}

TEST(VoxelDownsample, NearestToCentroidKeepsRealPoints) {
  const PointCloud c = cloud_with_holes(20000, 6);
  for (const VoxelGridOptions& o :
       {VoxelGridOptions{.voxel_size = 2.5f},
        VoxelGridOptions{.voxel_size = 1.0f, .min_points_per_voxel = 3}}) {
    std::vector<std::size_t> want;
    for (const auto& [key, acc] : reference_voxels(c, o)) {
      const Eigen::Vector3d centroid = acc.sum / static_cast<double>(acc.ids.size());
      std::size_t best = acc.ids[0];
      for (const std::size_t i : acc.ids) {
        if ((c.points[i].cast<double>() - centroid).squaredNorm() <
            (c.points[best].cast<double>() - centroid).squaredNorm()) {
          best = i;
        }
      }
      want.push_back(best);
    }
    EXPECT_EQ(voxel_downsample_indices(c, o), want);
    VoxelGridOptions nearest = o;
    nearest.mode = VoxelMode::NearestToCentroid;
    EXPECT_TRUE(voxel_downsample(c, nearest).identical_to(c.select(want)));
  }
}

TEST(VoxelDownsample, OriginMovesTheLattice) {
  PointCloud c;
  c.points = {{0.004f, 0, 0}, {0.006f, 0, 0}};
  EXPECT_EQ(voxel_downsample(c, {.voxel_size = 0.01f}).size(), 1u);
  EXPECT_EQ(
      voxel_downsample(c, {.voxel_size = 0.01f, .origin = Eigen::Vector3f(0.005f, 0, 0)}).size(),
      2u);
}

TEST(VoxelDownsample, RejectsBadOptions) {
  const PointCloud c = test::random_cloud(10, 7);
  for (const float size : {0.0f, -0.01f, std::nanf(""), INFINITY}) {
    try {
      voxel_downsample(c, {.voxel_size = size});
      ADD_FAILURE() << "no throw for voxel_size " << size;
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(e.option(), "voxel_size");
    }
  }
  try {
    voxel_downsample(c, {.origin = Eigen::Vector3f(0, std::nanf(""), 0)});
    ADD_FAILURE() << "no throw for a NaN origin";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.option(), "origin");
  }
  PointCloud broken = c;
  broken.intensity.pop_back();
  EXPECT_THROW(voxel_downsample(broken), InvalidArgument);
}

TEST(VoxelDownsample, SameResultForAnyThreadCount) {
  const PointCloud c = cloud_with_holes(400000, 8);
  for (const VoxelMode mode : {VoxelMode::Centroid, VoxelMode::NearestToCentroid}) {
    set_thread_limit(1);
    const PointCloud one = voxel_downsample(c, {.voxel_size = 0.5f, .mode = mode});
    set_thread_limit(0);
    const PointCloud all = voxel_downsample(c, {.voxel_size = 0.5f, .mode = mode});
    EXPECT_GT(one.size(), 10000u);
    EXPECT_TRUE(one.identical_to(all));
  }
}

TEST(VoxelDownsample, CountsEqualPclOnRealFiles) {
  CLOUDFORGE_REQUIRE_DATA(table, "clouds/table_scene_mug_stereo_textured.pcd");
  (void)table;
  std::ifstream fixture(std::string(CLOUDFORGE_FIXTURES_DIR) + "/pcl_voxel_counts.txt");
  ASSERT_TRUE(fixture) << "missing tests/fixtures/pcl_voxel_counts.txt";
  std::string line, file;
  PointCloud cloud;
  std::size_t checked = 0;
  while (std::getline(fixture, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    std::string tag_file, name, tag_leaf, tag_count;
    float leaf = 0;
    std::size_t count = 0;
    s >> tag_file >> name >> tag_leaf >> leaf >> tag_count >> count;
    ASSERT_EQ(tag_count, "count") << line;
    const auto path = test::data_file(name);
    if (!path) continue;
    if (name != file) {
      cloud = read_pcd(*path);
      file = name;
    }
    EXPECT_EQ(voxel_downsample(cloud, {.voxel_size = leaf}).size(), count) << line;
    EXPECT_EQ(voxel_downsample_indices(cloud, {.voxel_size = leaf}).size(), count) << line;
    ++checked;
  }
  EXPECT_GE(checked, 2u);
}
