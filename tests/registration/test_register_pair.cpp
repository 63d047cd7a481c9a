// register_pair, what `cloudforge register` runs: the real bunny scans without a guess, simulated
// partial scans of the bunny mesh from far guesses (where the reaching pyramid earns its place),
// and the trust verdict on results that must not be believed.
#include <cmath>

#include <gtest/gtest.h>

#include "cloudforge/io/io.hpp"
#include "cloudforge/registration/register_pair.hpp"
#include "cloudforge/search/triangle_bvh.hpp"
#include "cloudforge/synth/mesh_scanner.hpp"
#include "registration/global_cases.hpp"
#include "support/shapes.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

double angle_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180 / M_PI;
}

TEST(RegisterPair, RealBunnyScansWithoutAGuessMatchCarefulIcp) {
  CLOUDFORGE_REQUIRE_DATA(bun0, "clouds/bun0.pcd");
  CLOUDFORGE_REQUIRE_DATA(bun4, "clouds/bun4.pcd");
  const PointCloud s = read_point_cloud(bun0), t = read_point_cloud(bun4);
  const PairRegistration global = register_pair(s, t);
  EXPECT_TRUE(global.global_used);
  EXPECT_TRUE(global.trust.trusted) << testing::PrintToString(global.trust.reasons);
  const SimilarityTransform ref = test::bun0_to_bun4();
  EXPECT_LT(angle_deg(global.transform.rotation, ref.rotation), 1.0);
  EXPECT_LT((global.transform.translation - ref.translation).norm(), 0.002);
  // From a hand-made guess (34 degrees about -y): the same answer.
  SimilarityTransform guess;
  guess.rotation = Eigen::AngleAxisd(34 * M_PI / 180, -Eigen::Vector3d::UnitY()).matrix();
  guess.translation = Eigen::Vector3d(0.04, 0, 0.04);
  const PairRegistration fine = register_pair(s, t, {.initial = guess});
  EXPECT_FALSE(fine.global_used);
  EXPECT_LT(angle_deg(fine.transform.rotation, global.transform.rotation), 0.2);
  EXPECT_LT((fine.transform.translation - global.transform.translation).norm(), 5e-4);
}

// Two scans of the bunny 90 degrees apart (about 50% overlap), the source in a frame of its own.
struct ScanPair {
  PointCloud source, target;
  SimilarityTransform truth;  // source -> target
  double diagonal = 0;
};

ScanPair bunny_scans(const TriangleMesh& mesh, double apart_deg) {
  const TriangleBvh bvh(mesh);
  Eigen::AlignedBox3d box;
  for (const auto& v : mesh.vertices) box.extend(v.cast<double>());
  ScanPair p;
  p.diagonal = box.diagonal().norm();
  RangeScanOptions o{.noise_sigma = 0.0005, .seed = 4};
  o.sensor_to_world = orbit_viewpoints(box, 1, 1.6, 15, 30, Eigen::Vector3d::UnitY())[0];
  p.source = scan_mesh(mesh, bvh, o);
  o.sensor_to_world = orbit_viewpoints(box, 1, 1.6, 5, 30 + apart_deg, Eigen::Vector3d::UnitY())[0];
  o.seed = 5;
  p.target = scan_mesh(mesh, bvh, o);
  for (PointCloud* c : {&p.source, &p.target}) c->normals.clear();  // as a scanner gives them
  SimilarityTransform move;
  move.rotation = Eigen::AngleAxisd(2.0, Eigen::Vector3d(1, -2, 0.5).normalized()).matrix();
  move.translation = Eigen::Vector3d(0.3, -0.1, 0.2);
  transform_in_place(p.source, move);
  p.truth = move.inverse();
  return p;
}

// The truth followed by `deg` about an axis through the source's centre.
SimilarityTransform off_by(const ScanPair& p, double deg, const Eigen::Vector3d& axis) {
  Eigen::AlignedBox3d box;
  for (const auto& q : p.source.points) {
    if (is_finite(q)) box.extend(q.cast<double>());
  }
  const Eigen::Matrix3d r = Eigen::AngleAxisd(deg * M_PI / 180, axis.normalized()).matrix();
  SimilarityTransform g = p.truth;
  g.rotation = p.truth.rotation * r;
  g.translation = p.truth.rotation * (box.center() - r * box.center()) + p.truth.translation;
  return g;
}

constexpr double kFar = 90;  // degrees off (from 70 the finest level alone still makes it here)

TEST(RegisterPair, PartialScansFromFarOffWhereOneFineLevelFails) {
  CLOUDFORGE_REQUIRE_DATA(bunny, "meshes/stanford-bunny.obj");
  const ScanPair p = bunny_scans(read_mesh(bunny), 90);
  for (const Eigen::Vector3d& axis :
       {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 1), Eigen::Vector3d(-1, 1, 0)}) {
    const SimilarityTransform guess = off_by(p, kFar, axis);
    const PairRegistration r = register_pair(p.source, p.target, {.initial = guess});
    EXPECT_LT(angle_deg(r.transform.rotation, p.truth.rotation), 1.0) << axis.transpose();
    EXPECT_LT((r.transform.translation - p.truth.translation).norm(), 0.01 * p.diagonal);
    EXPECT_TRUE(r.trust.trusted) << testing::PrintToString(r.trust.reasons);
  }
  // The same guesses with only the finest level: at least one stays far from the truth.
  const PairRegistration any =
      register_pair(p.source, p.target, {.initial = off_by(p, kFar, {1, 0, 0})});
  double worst = 0;
  for (const Eigen::Vector3d& axis :
       {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 1), Eigen::Vector3d(-1, 1, 0)}) {
    IcpOptions fine{.initial = off_by(p, kFar, axis),
                    .metric = IcpMetric::Symmetric,
                    .kernel = RobustKernel::Tukey,
                    .estimate_normals = true};
    fine.pyramid = {any.levels.back()};
    worst = std::max(worst, angle_deg(estimate_icp(p.source, p.target, fine).transform.rotation,
                                      p.truth.rotation));
  }
  EXPECT_GT(worst, 5.0);
}

// From 100-140 degrees off, ICP from the guess alone ends in wrong basins that look good by
// fitness; the surface check flags them and the rotation search finds the right one.
TEST(RegisterPair, TheRotationSearchLeavesAWrongBasinTheSurfaceCheckFlags) {
  CLOUDFORGE_REQUIRE_DATA(bunny, "meshes/stanford-bunny.obj");
  const ScanPair p = bunny_scans(read_mesh(bunny), 90);
  std::size_t wrong_alone = 0, replaced = 0;
  for (const double deg : {100.0, 120.0, 140.0}) {
    for (const Eigen::Vector3d& axis :
         {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 1), Eigen::Vector3d(-1, 1, 0)}) {
      const SimilarityTransform guess = off_by(p, deg, axis);
      const PairRegistration alone =
          register_pair(p.source, p.target, {.initial = guess, .search_rotations = false});
      const bool wrong = angle_deg(alone.transform.rotation, p.truth.rotation) > 5;
      wrong_alone += wrong;
      // Never a wrong result called trusted.
      EXPECT_FALSE(wrong && alone.trust.trusted) << deg << " " << axis.transpose();
      EXPECT_EQ(alone.starts_searched, 0u);
      const PairRegistration r = register_pair(p.source, p.target, {.initial = guess});
      EXPECT_LT(angle_deg(r.transform.rotation, p.truth.rotation), 1.0) << deg;
      EXPECT_LT((r.transform.translation - p.truth.translation).norm(), 0.01 * p.diagonal);
      EXPECT_TRUE(r.trust.trusted) << testing::PrintToString(r.trust.reasons);
      EXPECT_EQ(r.search_replaced, !alone.trust.trusted);
      replaced += r.search_replaced;
      if (r.search_replaced) {
        EXPECT_EQ(r.starts_searched, 24u);
      }
    }
  }
  EXPECT_GT(wrong_alone, 0u);  // the search had something to do
  EXPECT_GE(replaced, wrong_alone);
}

TEST(RegisterPair, ASurfaceThatCrossesInsteadOfMeetingIsNotTrusted) {
  IcpResult r;
  r.converged = true;
  r.fitness = 0.65;
  r.inlier_rmse = 0.002;
  r.surface_fitness = 0.3;  // under half of the pairs on the surface
  r.information = Matrix6d::Identity();
  const Trust t = assess_registration(r, 0.005, 0.1);
  EXPECT_FALSE(t.trusted);
  ASSERT_EQ(t.reasons.size(), 1u);
  EXPECT_NE(t.reasons[0].find("surface"), std::string::npos) << t.reasons[0];
  r.surface_fitness = 0.6;
  EXPECT_TRUE(assess_registration(r, 0.005, 0.1).trusted);
}

TEST(RegisterPair, GlobalRegistrationOfPartialScansInUnrelatedFrames) {
  CLOUDFORGE_REQUIRE_DATA(bunny, "meshes/stanford-bunny.obj");
  const ScanPair p = bunny_scans(read_mesh(bunny), 70);
  const PairRegistration r = register_pair(p.source, p.target);
  EXPECT_TRUE(r.global_used);
  EXPECT_LT(angle_deg(r.transform.rotation, p.truth.rotation), 1.0);
  EXPECT_TRUE(r.trust.trusted) << testing::PrintToString(r.trust.reasons);
}

TEST(RegisterPair, APlaneOnAPlaneIsNotTrusted) {
  const PointCloud a = test::plane_grid({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 60, 60, 0.02f, 0.02f);
  PointCloud b = a;
  transform_in_place(b, SimilarityTransform::from_rigid(
                            Eigen::Isometry3d(Eigen::Translation3d(0.05, 0.03, 0.01))));
  const PairRegistration r = register_pair(b, a, {.initial = SimilarityTransform{}});
  EXPECT_FALSE(r.trust.trusted);
  EXPECT_EQ(r.fine.unconstrained.size(), 3u);
  const std::string reasons = testing::PrintToString(r.trust.reasons);
  EXPECT_NE(reasons.find("unconstrained"), std::string::npos) << reasons;
}

TEST(RegisterPair, CloudsThatDoNotOverlapAreNotTrusted) {
  const PointCloud a = test::bumpy_sphere(3000, 1);
  PointCloud b = test::bumpy_sphere(3000, 2);
  transform_in_place(
      b, SimilarityTransform::from_rigid(Eigen::Isometry3d(Eigen::Translation3d(50, 0, 0))));
  const PairRegistration r = register_pair(a, b, {.initial = SimilarityTransform{}});
  EXPECT_FALSE(r.trust.trusted);
  EXPECT_LT(r.fine.fitness, 0.01);
}

TEST(RegisterPair, TheAutomaticVoxelFollowsTheSpacingOfSparseClouds) {
  // A 1 x 1 m plane sampled every 2 cm: spacing 2 cm, above diagonal / 100 = 1.4 cm.
  const PointCloud a = test::plane_grid({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 51, 51, 0.02f, 0.02f);
  EXPECT_NEAR(auto_voxel_size(a, a), 0.02, 0.006);
  // Sampled every 2 mm, the diagonal rule takes over.
  const PointCloud dense =
      test::plane_grid({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 501, 501, 0.002f, 0.002f);
  EXPECT_NEAR(auto_voxel_size(dense, dense), std::sqrt(2.0) / 100, 1e-3);
}

}  // namespace
}  // namespace cloudforge
