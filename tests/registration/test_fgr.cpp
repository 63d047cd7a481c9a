// Fast Global Registration: partial, noisy views of the bunny under large known rotations, the
// real bun0 -> bun4 scans against the careful-ICP reference, determinism, flagged failures.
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

const GlobalOptions kFgr{.method = GlobalMethod::Fgr};

class FgrPartialOverlap : public ::testing::TestWithParam<double> {};

TEST_P(FgrPartialOverlap, GlobalThenIcpRecoversTheRotation) {
  CLOUDFORGE_REQUIRE_DATA(path, "meshes/stanford-bunny.obj");
  const TriangleMesh mesh = read_obj(path);
  const double degrees = GetParam();
  const test::PartialOverlapCase c =
      test::partial_overlap_case(mesh, degrees, static_cast<std::uint32_t>(degrees) + 7);
  const GlobalResult g = register_global(c.source, c.target, kFgr);
  ASSERT_TRUE(g.valid);
  EXPECT_LT(rotation_error_deg(g.transform, c.truth), 5.0) << degrees << " degrees";
  const IcpResult fine = test::refine(c, g.transform);
  EXPECT_LT(rotation_error_deg(fine.transform, c.truth), 1.0) << degrees << " degrees";
  EXPECT_LT(test::displacement_error(fine.transform, c.truth, c.source), 0.01 * c.diagonal);
}

INSTANTIATE_TEST_SUITE_P(Rotations, FgrPartialOverlap, ::testing::Values(30.0, 90.0, 150.0));

TEST(Fgr, RealScansMatchTheCarefulIcpReference) {
  CLOUDFORGE_REQUIRE_DATA(bun0, "clouds/bun0.pcd");
  CLOUDFORGE_REQUIRE_DATA(bun4, "clouds/bun4.pcd");
  const GlobalResult g = register_global(read_pcd(bun0), read_pcd(bun4), kFgr);
  ASSERT_TRUE(g.valid);
  EXPECT_LT(rotation_error_deg(g.transform, test::bun0_to_bun4()), 2.0);
}

// A bumpy sphere against a moved, re-sampled copy, with normals and features.
struct SpherePair {
  PointCloud source, target;
  FeatureHistograms source_features, target_features;
  SimilarityTransform truth;
};

SpherePair sphere_pair() {
  SpherePair p;
  p.target = test::bumpy_sphere(2500, 5);
  p.source = test::bumpy_sphere(2500, 6);
  p.truth = test::rigid(70, {1, -1, 2}, {0.3, 0.1, -0.2});
  transform_in_place(p.source, p.truth.inverse());
  for (auto* c : {&p.source, &p.target}) {
    NormalOptions n;
    n.neighborhood = Neighborhood::hybrid(30, 0.15f);
    add_normals(*c, n);
  }
  p.source_features = estimate_fpfh(p.source, {.neighborhood = Neighborhood::hybrid(100, 0.4f)});
  p.target_features = estimate_fpfh(p.target, {.neighborhood = Neighborhood::hybrid(100, 0.4f)});
  return p;
}

TEST(Fgr, RecoversAKnownMotionOfAResampledShape) {
  const SpherePair p = sphere_pair();
  const GlobalResult r = estimate_fgr(p.source, p.target, p.source_features, p.target_features,
                                      {.max_correspondence_distance = 0.05});
  ASSERT_TRUE(r.valid);
  EXPECT_LT(rotation_error_deg(r.transform, p.truth), 3.0);
  EXPECT_EQ(r.transform.scale, 1.0);
}

TEST(Fgr, SameBitsWhateverTheThreadCount) {
  const SpherePair p = sphere_pair();
  const FgrOptions o{.max_correspondence_distance = 0.05};
  set_thread_limit(1);
  const GlobalResult one =
      estimate_fgr(p.source, p.target, p.source_features, p.target_features, o);
  set_thread_limit(0);
  const GlobalResult all =
      estimate_fgr(p.source, p.target, p.source_features, p.target_features, o);
  EXPECT_EQ(one.transform.matrix(), all.transform.matrix());
  EXPECT_EQ(one.inliers, all.inliers);
  EXPECT_EQ(one.correspondences, all.correspondences);
}

TEST(Fgr, NoConsistentTuplesIsFlaggedNotReturned) {
  // Every target descriptor alike: all matches land on one target point, so no tuple keeps its
  // edge lengths and nothing is left to optimise.
  SpherePair p = sphere_pair();
  for (std::size_t i = 1; i < p.target.size(); ++i) {
    std::copy_n(p.target_features.values.begin(), kFpfhBins,
                p.target_features.values.begin() + static_cast<std::ptrdiff_t>(i * kFpfhBins));
  }
  const GlobalResult r = estimate_fgr(p.source, p.target, p.source_features, p.target_features,
                                      {.max_correspondence_distance = 0.05});
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(r.correspondences, 0u);
  EXPECT_EQ(r.transform.matrix(), Eigen::Matrix4d::Identity());
}

TEST(Fgr, BadInputIsOneClearError) {
  const SpherePair p = sphere_pair();
  const auto fails = [&](FgrOptions o, const std::string& option, const PointCloud* source,
                         const FeatureHistograms* features) {
    try {
      estimate_fgr(*source, p.target, *features, p.target_features, o);
      ADD_FAILURE() << "no error for " << option;
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(e.option(), option);
    }
  };
  const PointCloud empty;
  const FeatureHistograms none{.bins = kFpfhBins};
  fails({}, "source", &empty, &none);
  FeatureHistograms mismatched = p.source_features;
  mismatched.values.resize(mismatched.values.size() - kFpfhBins);
  fails({}, "source_features", &p.source, &mismatched);
  FeatureHistograms blank = p.source_features;
  std::fill(blank.values.begin(), blank.values.end(), NAN);
  fails({}, "correspondences", &p.source, &blank);
  fails({.max_correspondence_distance = -1}, "max_correspondence_distance", &p.source,
        &p.source_features);
  fails({.division_factor = 1}, "division_factor", &p.source, &p.source_features);
  fails({.tuple_scale = 1}, "tuple_scale", &p.source, &p.source_features);
  EXPECT_EQ(name_of<GlobalMethod>(kGlobalMethodNames, GlobalMethod::Fgr), "fgr");
  EXPECT_EQ(value_named<GlobalMethod>(kGlobalMethodNames, "ransac"), GlobalMethod::Ransac);
}

}  // namespace
}  // namespace cloudforge
