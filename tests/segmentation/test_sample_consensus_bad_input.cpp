// Bad input to the sample consensus engine: one clear InvalidArgument naming the option, and a
// model that cannot be found as a result with zero inliers and a note.
#include <gtest/gtest.h>

#include <limits>

#include "cloudforge/core/error.hpp"
#include "cloudforge/segmentation/sample_consensus.hpp"
#include "segmentation/sac_scenes.hpp"

namespace cloudforge {
namespace {

PointCloud small_plane() {
  return test::shape_scene(test::plane_surface({0, 0, 1}, 0), 200, 50, 0.001, 1);
}

// The option an InvalidArgument names (empty when nothing was thrown).
std::string rejected(const PointCloud& cloud, const SacOptions& o) {
  try {
    estimate_sample_consensus(cloud, o);
  } catch (const InvalidArgument& e) {
    return e.option();
  }
  return {};
}

TEST(SacBadInput, TolerancesZeroNanOrNegative) {
  const PointCloud c = small_plane();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (double t : {0.0, -0.01, nan, std::numeric_limits<double>::infinity()}) {
    EXPECT_EQ(rejected(c, {.distance_threshold = t}), "distance_threshold") << t;
  }
  EXPECT_EQ(rejected(c, {.max_iterations = 0}), "max_iterations");
  EXPECT_EQ(rejected(c, {.confidence = 1.0}), "confidence");
  EXPECT_EQ(rejected(c, {.confidence = nan}), "confidence");
  EXPECT_EQ(rejected(c, {.model = SacModel::PerpendicularPlane, .axis = {0, 0, 0}}), "axis");
  EXPECT_EQ(rejected(c, {.model = SacModel::ParallelPlane, .max_axis_angle_deg = 0}),
            "max_axis_angle_deg");
  EXPECT_EQ(rejected(c, {.normal_distance_weight = 1.5}), "normal_distance_weight");
  EXPECT_EQ(rejected(c, {.min_radius = -1}), "min_radius");
  EXPECT_EQ(rejected(c, {.min_radius = 1, .max_radius = 1}), "max_radius");
  EXPECT_EQ(rejected(c, {.max_radius = nan}), "max_radius");
  EXPECT_EQ(rejected(c, {.min_half_angle_deg = 30, .max_half_angle_deg = 20}),
            "max_half_angle_deg");
  EXPECT_EQ(rejected(c, {.lo_iterations = 0}), "lo_iterations");
  EXPECT_EQ(rejected(c, {.lo_iterations = 1000000000}), "lo_iterations");
}

TEST(SacBadInput, EmptyCloudAndTooFewPoints) {
  EXPECT_EQ(rejected(PointCloud{}, {}), "cloud");
  PointCloud two;
  two.points = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_EQ(rejected(two, {}), "cloud");                    // a plane needs 3
  EXPECT_EQ(rejected(two, {.model = SacModel::Line}), "");  // a line needs 2
  PointCloud nan_points = two;
  nan_points.points.push_back(Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  EXPECT_EQ(rejected(nan_points, {}), "cloud");  // only 2 finite
}

TEST(SacBadInput, CylinderAndConeNeedNormals) {
  PointCloud c = small_plane();
  c.normals.clear();
  for (SacModel m : {SacModel::Cylinder, SacModel::Cone}) {
    try {
      estimate_sample_consensus(c, {.model = m});
      FAIL() << "no error";
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(e.option(), "normals");
      EXPECT_NE(std::string(e.what()).find("features.normals"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(rejected(c, {.use_normals = true}), "normals");
}

TEST(SacBadInput, OutOfRangeIndices) {
  const PointCloud c = small_plane();
  const std::vector<std::size_t> bad{0, 1, 2, c.points.size()};
  EXPECT_THROW(estimate_sample_consensus_on(c, bad, {}), InvalidArgument);
}

TEST(SacBadInput, ModelNotFoundIsAResultWithANote) {
  // Only a vertical plane: no sample gives a plane across the z axis.
  const PointCloud wall = test::shape_scene(test::plane_surface({1, 0, 0}, 0), 500, 0, 0.0, 2);
  const SacResult r = estimate_sample_consensus(
      wall, {.model = SacModel::PerpendicularPlane, .max_iterations = 50});
  EXPECT_EQ(r.inlier_count, 0u);
  EXPECT_TRUE(r.inliers.empty());
  EXPECT_TRUE(r.coefficients.empty());
  EXPECT_FALSE(r.converged);
  EXPECT_FALSE(r.note.empty());
}

TEST(SacBadInput, AllPointsCoincidentIsANoteNotACrash) {
  PointCloud same;
  same.points.assign(100, Eigen::Vector3f(1, 2, 3));
  for (SacModel m : {SacModel::Plane, SacModel::Line, SacModel::Sphere, SacModel::Circle3D}) {
    const SacResult r = estimate_sample_consensus(same, {.model = m, .max_iterations = 20});
    EXPECT_EQ(r.inlier_count, 0u);
    EXPECT_FALSE(r.note.empty());
  }
}

TEST(SacBadInput, HugeMaxIterationsIsACapNotAnAllocation) {
  // The plane is found and the confidence stops the search long before the cap.
  const SacResult r = estimate_sample_consensus(
      small_plane(), {.max_iterations = std::numeric_limits<std::size_t>::max()});
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.iterations, 100u);
  PointCloud same;
  same.points.assign(10, Eigen::Vector3f(1, 2, 3));
  // Every draw degenerate: the saturated failure budget still ends the search.
  const SacResult none = estimate_sample_consensus(
      same,
      {.model = SacModel::Line, .max_iterations = std::numeric_limits<std::size_t>::max() / 64});
  EXPECT_EQ(none.inlier_count, 0u);
}

TEST(SacBadInput, MultiModelOptions) {
  const PointCloud c = small_plane();
  EXPECT_THROW(extract_models(c, {.min_inliers = 0}), InvalidArgument);
  EXPECT_THROW(extract_models(c, {.max_models = 0}), InvalidArgument);
  EXPECT_THROW(extract_models(PointCloud{}, {}), InvalidArgument);
}

}  // namespace
}  // namespace cloudforge
