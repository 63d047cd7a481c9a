// FPFH RANSAC with pre-rejection: partial, noisy views of the bunny under large known rotations,
// the real bun0 -> bun4 scans against a reference from careful ICP, the same bits on every thread
// count, and one clear error (or a flagged result) for each kind of bad input.
#include <cmath>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/features/fpfh.hpp"
#include "cloudforge/features/normals.hpp"
#include "cloudforge/io/obj/obj.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "cloudforge/registration/global.hpp"
#include "cloudforge/registration/icp.hpp"
#include "registration/global_cases.hpp"
#include "support/shapes.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

using test::rotation_error_deg;

// A cloud with normals and FPFH, for the calls that take prepared clouds.
struct Described {
  PointCloud cloud;
  FeatureHistograms features;
};

Described described(PointCloud c, float normal_radius, float feature_radius) {
  NormalOptions n;
  n.neighborhood = Neighborhood::hybrid(30, normal_radius);
  add_normals(c, n);
  Described d;
  d.features = estimate_fpfh(c, {.neighborhood = Neighborhood::hybrid(100, feature_radius)});
  d.cloud = std::move(c);
  return d;
}

// A bumpy sphere and a moved, re-sampled copy (no data files needed).
std::pair<Described, Described> sphere_pair() {
  PointCloud target = test::bumpy_sphere(2500, 5);
  PointCloud source = test::bumpy_sphere(2500, 6);
  transform_in_place(source, test::rigid(70, {1, -1, 2}, {0.3, 0.1, -0.2}));
  return {described(source, 0.15f, 0.4f), described(target, 0.15f, 0.4f)};
}

class PartialOverlap : public ::testing::TestWithParam<double> {};

TEST_P(PartialOverlap, GlobalThenIcpRecoversTheRotation) {
  CLOUDFORGE_REQUIRE_DATA(path, "meshes/stanford-bunny.obj");
  const TriangleMesh mesh = read_obj(path);
  const double degrees = GetParam();
  const test::PartialOverlapCase c =
      test::partial_overlap_case(mesh, degrees, static_cast<std::uint32_t>(degrees));
  const GlobalResult g = register_global(c.source, c.target);
  ASSERT_TRUE(g.valid);
  EXPECT_LT(rotation_error_deg(g.transform, c.truth), 5.0) << degrees << " degrees";
  EXPECT_GT(g.fitness, 0.3);
  const IcpResult fine = test::refine(c, g.transform);
  EXPECT_LT(rotation_error_deg(fine.transform, c.truth), 1.0) << degrees << " degrees";
  EXPECT_LT(test::displacement_error(fine.transform, c.truth, c.source), 0.01 * c.diagonal);
}

INSTANTIATE_TEST_SUITE_P(Rotations, PartialOverlap, ::testing::Values(30.0, 90.0, 150.0));

TEST(GlobalRansac, RealScansMatchTheCarefulIcpReference) {
  CLOUDFORGE_REQUIRE_DATA(bun0, "clouds/bun0.pcd");
  CLOUDFORGE_REQUIRE_DATA(bun4, "clouds/bun4.pcd");
  const PointCloud source = read_pcd(bun0), target = read_pcd(bun4);
  const GlobalResult g = register_global(source, target);
  ASSERT_TRUE(g.valid);
  EXPECT_LT(rotation_error_deg(g.transform, test::bun0_to_bun4()), 2.0);
}

TEST(GlobalRansac, SameBitsWhateverTheThreadCount) {
  const auto [source, target] = sphere_pair();
  const RansacOptions o{.max_correspondence_distance = 0.05, .max_iterations = 4000};
  set_thread_limit(1);
  const GlobalResult one =
      estimate_ransac_prerejective(source.cloud, target.cloud, source.features, target.features, o);
  set_thread_limit(0);
  const GlobalResult all =
      estimate_ransac_prerejective(source.cloud, target.cloud, source.features, target.features, o);
  ASSERT_TRUE(one.valid);
  EXPECT_EQ(one.transform.matrix(), all.transform.matrix());
  EXPECT_EQ(one.inliers, all.inliers);
  EXPECT_EQ(one.inlier_rmse, all.inlier_rmse);
  EXPECT_EQ(one.iterations, all.iterations);
  const GlobalResult other_seed = estimate_ransac_prerejective(
      source.cloud, target.cloud, source.features, target.features,
      {.max_correspondence_distance = 0.05, .max_iterations = 4000, .seed = 2});
  EXPECT_NE(one.transform.matrix(), other_seed.transform.matrix());  // the seed is used
}

TEST(GlobalRansac, NothingConsistentIsFlaggedNotReturned) {
  // The target is the source at twice the size: no rigid sample keeps its edge lengths.
  const auto [source, unused] = sphere_pair();
  Described big = source;
  for (auto& p : big.cloud.points) p *= 2;
  const GlobalResult r = estimate_ransac_prerejective(source.cloud, big.cloud, source.features,
                                                      big.features, {.max_iterations = 2000});
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(r.transform.matrix(), Eigen::Matrix4d::Identity());
  EXPECT_EQ(r.iterations, 2000u);
}

TEST(GlobalRansac, BadInputIsOneClearError) {
  const auto [s, t] = sphere_pair();
  const auto fails = [](auto call, const std::string& option) {
    try {
      call();
      ADD_FAILURE() << "no error for " << option;
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(e.option(), option);
    }
  };
  // The call under test with one argument changed.
  const auto ransac = [](const PointCloud& a, const PointCloud& b, const FeatureHistograms& fa,
                         const FeatureHistograms& fb, RansacOptions o = {}) {
    return [a, b, fa, fb, o] { estimate_ransac_prerejective(a, b, fa, fb, o); };
  };
  const PointCloud empty;
  const FeatureHistograms none{.bins = kFpfhBins};
  fails(ransac(empty, t.cloud, none, t.features), "source");
  fails(ransac(s.cloud, empty, s.features, none), "target");
  PointCloud nan = s.cloud;
  for (auto& p : nan.points) p.x() = NAN;
  fails(ransac(nan, t.cloud, s.features, t.features), "source");
  FeatureHistograms short_features = s.features;
  short_features.values.resize(short_features.values.size() - kFpfhBins);
  fails(ransac(s.cloud, t.cloud, short_features, t.features), "source_features");
  FeatureHistograms blank = t.features;
  std::fill(blank.values.begin(), blank.values.end(), NAN);
  fails(ransac(s.cloud, t.cloud, s.features, blank), "correspondences");
  PointCloud bare = s.cloud;
  bare.normals.clear();
  fails(ransac(bare, t.cloud, s.features, t.features, {.max_normal_angle_deg = 30}),
        "source.normals");
  fails(ransac(s.cloud, t.cloud, s.features, t.features, {.max_correspondence_distance = 0}),
        "max_correspondence_distance");
  fails(ransac(s.cloud, t.cloud, s.features, t.features, {.edge_similarity = 1}),
        "edge_similarity");
  fails(ransac(s.cloud, t.cloud, s.features, t.features, {.confidence = 1}), "confidence");
  fails([&] { register_global(s.cloud, t.cloud, {.voxel_size = -1}); }, "voxel_size");
  fails([&] { register_global(nan, t.cloud); }, "source");
}

}  // namespace
}  // namespace cloudforge
