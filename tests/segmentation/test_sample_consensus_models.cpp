// Every model on a synthetic scene of its shape with noise and 30% outliers: the recovered
// parameters within stated tolerances (angles in degrees, radii in per cent).
#include <algorithm>

#include <gtest/gtest.h>

#include "cloudforge/segmentation/sample_consensus.hpp"
#include "segmentation/sac_scenes.hpp"

namespace cloudforge {
namespace {

constexpr std::size_t kOn = 7000, kOff = 3000;
constexpr double kSigma = 0.002;

Eigen::Vector3d vec(const SacResult& r, std::size_t at) {
  return {r.coefficients[at], r.coefficients[at + 1], r.coefficients[at + 2]};
}

double on_shape_fraction(const SacResult& r) {
  std::size_t hit = 0;
  for (std::size_t i : r.inliers) hit += i < kOn ? 1 : 0;
  return static_cast<double>(hit) / kOn;
}

// Distance from point p to the line through a along the unit u.
double line_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& u) {
  return (p - a - (p - a).dot(u) * u).norm();
}

TEST(SacModels, Sphere) {
  const Eigen::Vector3d c(0.2, -0.1, 0.3);
  const PointCloud cloud = test::shape_scene(test::sphere_surface(c, 0.4), kOn, kOff, kSigma, 3);
  const SacResult r = estimate_sample_consensus(cloud, {.model = SacModel::Sphere});
  ASSERT_EQ(r.coefficients.size(), 4u) << r.note;
  EXPECT_LT((vec(r, 0) - c).norm(), 0.002);          // metres
  EXPECT_NEAR(r.coefficients[3], 0.4, 0.4 * 0.005);  // 0.5 %
  EXPECT_GT(on_shape_fraction(r), 0.99);
}

TEST(SacModels, SphereWithNormalWeighting) {
  // 7000 points with their true normals and 3000 more on the same shell with random normals:
  // only the angle term tells them apart.
  const Eigen::Vector3d c(0.2, -0.1, 0.3);
  PointCloud cloud = test::shape_scene(test::sphere_surface(c, 0.4), kOn + kOff, 0, kSigma, 4);
  std::mt19937 rng(40);
  for (std::size_t i = kOn; i < cloud.points.size(); ++i) {
    cloud.normals[i] = test::random_unit(rng).cast<float>();
  }
  const SacResult r = estimate_sample_consensus(
      cloud, {.model = SacModel::Sphere, .use_normals = true, .normal_distance_weight = 0.1});
  ASSERT_EQ(r.coefficients.size(), 4u) << r.note;
  EXPECT_LT((vec(r, 0) - c).norm(), 0.002);
  EXPECT_NEAR(r.coefficients[3], 0.4, 0.4 * 0.005);
  const auto shell_outliers = [](const SacResult& s) {
    return std::count_if(s.inliers.begin(), s.inliers.end(),
                         [](std::size_t i) { return i >= kOn; });
  };
  EXPECT_LT(shell_outliers(r), 150);  // 5% of them
  EXPECT_GT(on_shape_fraction(r), 0.97);
  const SacResult plain = estimate_sample_consensus(cloud, {.model = SacModel::Sphere});
  EXPECT_GT(shell_outliers(plain), 2850);
}

TEST(SacModels, Cylinder) {
  const Eigen::Vector3d p(0.1, 0.2, -0.1), a = Eigen::Vector3d(0.2, 0.3, 1).normalized();
  const PointCloud cloud =
      test::shape_scene(test::cylinder_surface(p, a, 0.25), kOn, kOff, kSigma, 5);
  const SacResult r = estimate_sample_consensus(
      cloud, {.model = SacModel::Cylinder, .normal_distance_weight = 0.1});
  ASSERT_EQ(r.coefficients.size(), 7u) << r.note;
  EXPECT_LT(test::axis_angle_deg(vec(r, 3), a), 0.5);  // degrees
  EXPECT_NEAR(vec(r, 3).norm(), 1.0, 1e-9);
  EXPECT_LT(line_distance(vec(r, 0), p, a), 0.002);   // the reported point is on the axis
  EXPECT_NEAR(r.coefficients[6], 0.25, 0.25 * 0.01);  // 1 %
  EXPECT_GT(on_shape_fraction(r), 0.99);
}

TEST(SacModels, CylinderWithBlendedDistance) {
  const Eigen::Vector3d p(0.1, 0.2, -0.1), a = Eigen::Vector3d(0.2, 0.3, 1).normalized();
  const PointCloud cloud =
      test::shape_scene(test::cylinder_surface(p, a, 0.25), kOn, kOff, kSigma, 6);
  const SacResult r = estimate_sample_consensus(
      cloud, {.model = SacModel::Cylinder, .use_normals = true, .normal_distance_weight = 0.1});
  ASSERT_EQ(r.coefficients.size(), 7u) << r.note;
  EXPECT_LT(test::axis_angle_deg(vec(r, 3), a), 0.5);
  EXPECT_NEAR(r.coefficients[6], 0.25, 0.25 * 0.01);
}

TEST(SacModels, Cone) {
  const Eigen::Vector3d apex(0.0, 0.1, -0.5), a = Eigen::Vector3d(0.1, -0.2, 1).normalized();
  const double angle = 25 * M_PI / 180;
  const PointCloud cloud =
      test::shape_scene(test::cone_surface(apex, a, angle), kOn, kOff, kSigma, 7);
  const SacResult r = estimate_sample_consensus(cloud, {.model = SacModel::Cone});
  ASSERT_EQ(r.coefficients.size(), 7u) << r.note;
  EXPECT_GT(vec(r, 3).dot(a), 0.99);                       // into the cone, as documented
  EXPECT_LT(test::axis_angle_deg(vec(r, 3), a), 1.0);      // degrees
  EXPECT_NEAR(r.coefficients[6] * 180 / M_PI, 25.0, 0.5);  // degrees
  EXPECT_LT((vec(r, 0) - apex).norm(), 0.01);              // metres
  EXPECT_GT(on_shape_fraction(r), 0.98);
}

TEST(SacModels, Circle3D) {
  const Eigen::Vector3d c(0.1, 0.0, 0.2), n = Eigen::Vector3d(1, 1, 1).normalized();
  const PointCloud cloud = test::shape_scene(test::circle_curve(c, 0.5, n), 3000, 1300, kSigma, 8);
  const SacResult r = estimate_sample_consensus(cloud, {.model = SacModel::Circle3D});
  ASSERT_EQ(r.coefficients.size(), 7u) << r.note;
  EXPECT_LT((vec(r, 0) - c).norm(), 0.002);
  EXPECT_NEAR(r.coefficients[3], 0.5, 0.5 * 0.005);
  EXPECT_LT(test::axis_angle_deg(vec(r, 4), n), 0.5);
}

TEST(SacModels, Line) {
  const Eigen::Vector3d a(0.1, -0.2, 0.3), u = Eigen::Vector3d(2, -1, 0.5).normalized();
  const auto line = [&](double, double t, Eigen::Vector3d& p, Eigen::Vector3d& n) {
    p = a + (t - 0.5) * 1.5 * u;
    n = u.unitOrthogonal();
  };
  const PointCloud cloud = test::shape_scene(line, 3000, 1300, kSigma, 9);
  const SacResult r = estimate_sample_consensus(cloud, {.model = SacModel::Line});
  ASSERT_EQ(r.coefficients.size(), 6u) << r.note;
  EXPECT_LT(test::axis_angle_deg(vec(r, 3), u), 0.2);
  EXPECT_LT(line_distance(vec(r, 0), a, u), 0.001);
}

// A horizontal floor z = -0.3 (4000 points) and a vertical wall x = 0.4 (6000 points, the
// larger): the constrained planes pick the one their axis allows.
PointCloud floor_and_wall() {
  PointCloud floor = test::shape_scene(test::plane_surface({0, 0, 1}, 0.3), 4000, 0, kSigma, 10);
  const PointCloud wall =
      test::shape_scene(test::plane_surface({1, 0, 0}, -0.4), 6000, 3000, kSigma, 11);
  floor.points.insert(floor.points.end(), wall.points.begin(), wall.points.end());
  floor.normals.insert(floor.normals.end(), wall.normals.begin(), wall.normals.end());
  return floor;
}

TEST(SacModels, PerpendicularPlaneFollowsTheAxis) {
  const PointCloud cloud = floor_and_wall();
  const SacResult any = estimate_sample_consensus(cloud, {});
  EXPECT_GT(std::abs(any.coefficients[0]), 0.999);  // the larger wall
  const SacResult r = estimate_sample_consensus(
      cloud, {.model = SacModel::PerpendicularPlane, .axis = {0, 0, 1}, .max_axis_angle_deg = 5});
  ASSERT_EQ(r.coefficients.size(), 4u) << r.note;
  EXPECT_LT(test::axis_angle_deg(vec(r, 0), {0, 0, 1}), 0.2);
  EXPECT_NEAR(std::abs(r.coefficients[3]), 0.3, 0.001);
  EXPECT_GT(r.inlier_count, 3900u);
}

TEST(SacModels, ParallelPlaneFollowsTheAxis) {
  const PointCloud cloud = floor_and_wall();
  const SacResult r = estimate_sample_consensus(
      cloud, {.model = SacModel::ParallelPlane, .axis = {0, 0, 1}, .max_axis_angle_deg = 5});
  ASSERT_EQ(r.coefficients.size(), 4u) << r.note;
  EXPECT_LT(test::axis_angle_deg(vec(r, 0), {1, 0, 0}), 0.2);
  EXPECT_NEAR(std::abs(r.coefficients[3]), 0.4, 0.001);
}

TEST(SacModels, RadiusLimitsRejectOtherSpheres) {
  const Eigen::Vector3d c(0.2, -0.1, 0.3);
  const PointCloud cloud = test::shape_scene(test::sphere_surface(c, 0.4), kOn, kOff, kSigma, 12);
  const SacResult r = estimate_sample_consensus(
      cloud, {.model = SacModel::Sphere, .min_radius = 0.6, .max_radius = 2.0});
  // The true sphere is out of range: whatever is found is not it.
  if (!r.coefficients.empty()) {
    EXPECT_GE(r.coefficients[3], 0.6);
  }
  EXPECT_LT(on_shape_fraction(r), 0.5);
}

}  // namespace
}  // namespace cloudforge
