#include "cloudforge/features/fpfh.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/features/normals.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "features/pcl_feature_fixture.hpp"
#include "support/shapes.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

// A bumpy sphere (varied features) with estimated normals.
PointCloud sphere_with_normals(std::size_t n, std::uint32_t seed) {
  PointCloud c = test::bumpy_sphere(n, seed);
  add_normals(c, {.neighborhood = Neighborhood::knn(15), .orient = NormalOrientation::None});
  return c;
}

TEST(Fpfh, MatchesPclOnBunny) {
  CLOUDFORGE_REQUIRE_DATA(path, "clouds/bun0.pcd");
  const test::PclFeatureFixture fx = test::read_pcl_feature_fixture();
  ASSERT_EQ(fx.fpfh.size(), 16u);
  const PointCloud c = read_pcd(path);
  ASSERT_TRUE(c.has_normals());
  const FeatureHistograms h =
      estimate_fpfh(c, {.neighborhood = Neighborhood::within(static_cast<float>(fx.fpfh_radius))});
  ASSERT_EQ(h.bins, kFpfhBins);
  EXPECT_EQ(h.invalid, 0u);
  std::size_t compared = 0;
  for (const auto& row : fx.fpfh) {
    ASSERT_EQ(row.values.size(), kFpfhBins);
    const auto ours = h.of(row.index);
    for (std::size_t b = 0; b < kFpfhBins; ++b) {
      EXPECT_NEAR(ours[b], row.values[b], 2e-3f) << "point " << row.index << " bin " << b;
      ++compared;
    }
  }
  EXPECT_EQ(compared, 16u * 33u);
}

TEST(Fpfh, SubHistogramsSumTo100AndAreRotationInvariant) {
  PointCloud c = sphere_with_normals(3000, 4);
  const FeatureHistograms a = estimate_fpfh(c, {.neighborhood = Neighborhood::within(0.2f)});
  for (std::size_t i = 0; i < c.size(); ++i) {
    for (std::size_t s = 0; s < 3; ++s) {
      double sum = 0;
      for (std::size_t b = 0; b < 11; ++b) sum += a.of(i)[s * 11 + b];
      ASSERT_NEAR(sum, 100.0, 1e-3) << i;
    }
  }
  const Eigen::Matrix3f r =
      Eigen::AngleAxisf(0.7f, Eigen::Vector3f(1, 2, 3).normalized()).toRotationMatrix();
  for (std::size_t i = 0; i < c.size(); ++i) {
    c.points[i] = r * c.points[i] + Eigen::Vector3f(0.5f, -1, 2);
    c.normals[i] = r * c.normals[i];
  }
  const FeatureHistograms b = estimate_fpfh(c, {.neighborhood = Neighborhood::within(0.2f)});
  double l1 = 0;
  for (std::size_t i = 0; i < a.values.size(); ++i) l1 += std::abs(a.values[i] - b.values[i]);
  // Bins may flip for values on an edge; on average the histograms are the same.
  EXPECT_LT(l1 / static_cast<double>(c.size()), 1.0);
}

TEST(Fpfh, NaNForMissingNormalsAndThrowsWithoutNormals) {
  PointCloud c = sphere_with_normals(500, 5);
  c.normals[7] = Eigen::Vector3f::Constant(std::nanf(""));
  c.points[9] = Eigen::Vector3f::Constant(std::nanf(""));
  const std::size_t invalid = add_fpfh(c, {.neighborhood = Neighborhood::within(0.3f)}).invalid;
  EXPECT_EQ(invalid, 2u);
  const Attribute* f = c.extra.find("fpfh");
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->count, kFpfhBins);
  EXPECT_TRUE(std::isnan(f->get(7, 0)));
  EXPECT_TRUE(std::isnan(f->get(9, 32)));
  EXPECT_FALSE(std::isnan(f->get(8, 0)));
  c.normals.clear();
  EXPECT_THROW(estimate_fpfh(c), InvalidArgument);
}

TEST(Fpfh, DeterministicAcrossThreadCounts) {
  const PointCloud c = sphere_with_normals(20000, 6);
  set_thread_limit(1);
  const FeatureHistograms a = estimate_fpfh(c, {.neighborhood = Neighborhood::within(0.08f)});
  set_thread_limit(0);
  const FeatureHistograms b = estimate_fpfh(c, {.neighborhood = Neighborhood::within(0.08f)});
  EXPECT_EQ(a.values, b.values);
}

}  // namespace
TEST(Fpfh, HybridNeighbourhoodsEqualRadiusOnesWhenKIsNotBinding) {
  // Hybrid lists come from the all-points kNN search cut at the radius, radius lists from the
  // kd-tree: with k above every count within the radius both must give the same histograms.
  const PointCloud c = sphere_with_normals(20000, 8);
  const FeatureHistograms radius = estimate_fpfh(c, {.neighborhood = Neighborhood::within(0.08f)});
  const FeatureHistograms hybrid =
      estimate_fpfh(c, {.neighborhood = Neighborhood::hybrid(300, 0.08f)});
  EXPECT_EQ(radius.values, hybrid.values);
  EXPECT_EQ(radius.invalid, hybrid.invalid);
}

}  // namespace cloudforge
