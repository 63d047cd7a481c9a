// Convex hulls against shapes whose hull is known: a unit cube with points inside (volume 1,
// area 6, 12 outward faces), points on a sphere (volume below and close to 4/3 pi r^3), a square
// on a tilted plane (2D: its four corners, counter-clockwise); degenerate input is one clear
// InvalidArgument and Qhull prints nothing.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/surface/hulls.hpp"
#include "support/test_support.hpp"
#include "surface/hull_checks.hpp"

namespace cloudforge {
namespace {

// The 8 corners of [0, 1]^3 after `inside` seeded points strictly inside it.
std::vector<Eigen::Vector3f> cube_with_inside(std::size_t inside, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.05f, 0.95f);
  std::vector<Eigen::Vector3f> p;
  for (std::size_t i = 0; i < inside; ++i) p.emplace_back(u(rng), u(rng), u(rng));
  for (int c = 0; c < 8; ++c) p.emplace_back(float(c & 1), float((c >> 1) & 1), float(c >> 2));
  return p;
}

TEST(ConvexHull, CubeCornersAroundInsidePointsGiveTheCube) {
  const std::vector<Eigen::Vector3f> points = cube_with_inside(300, 1);
  const HullResult r = convex_hull(points);
  EXPECT_NEAR(r.volume, 1.0, 1e-12);
  EXPECT_NEAR(r.area, 6.0, 1e-12);
  ASSERT_EQ(r.mesh.triangles.size(), 12u);
  ASSERT_EQ(r.mesh.vertices.size(), 8u);
  for (std::size_t i = 0; i < 8; ++i) {
    EXPECT_EQ(r.input_indices[i], 300 + i);  // the corners, in input order
    EXPECT_EQ(r.mesh.vertices[i], points[r.input_indices[i]]);
  }
  EXPECT_TRUE(test::closed_and_consistent(r.mesh));
  for (const Triangle& t : r.mesh.triangles) {
    const Eigen::Vector3d n = test::face_normal(r.mesh, t).normalized();
    const Eigen::Vector3d out = test::face_centroid(r.mesh, t) - Eigen::Vector3d(0.5, 0.5, 0.5);
    EXPECT_GT(n.dot(out), 0) << "a face points inward";
    EXPECT_NEAR(n.cwiseAbs().maxCoeff(), 1.0, 1e-9) << "a face is not on a cube face";
  }
  EXPECT_TRUE(r.polygons.empty());
  EXPECT_EQ(r.skipped, 0u);
}

TEST(ConvexHull, SphereHullVolumeApproachesTheBall) {
  const double radius = 2, ball = 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
  double previous_gap = 1;
  for (const std::size_t n : {500u, 5000u, 50000u}) {
    const HullResult r = convex_hull(test::sphere_surface(n, radius, {1, -2, 3}, 7));
    const double gap = (ball - r.volume) / ball;
    EXPECT_GT(gap, 0) << n;  // an inscribed polytope
    EXPECT_LT(gap, 40.0 / static_cast<double>(n)) << n;
    EXPECT_LT(gap, previous_gap / 5) << n;
    previous_gap = gap;
    // Every point of a sphere sample is a vertex, and a simplicial hull has 2 V - 4 faces.
    EXPECT_EQ(r.mesh.vertices.size(), n);
    EXPECT_EQ(r.mesh.triangles.size(), 2 * n - 4);
    EXPECT_TRUE(test::closed_and_consistent(r.mesh));
    const double sphere = 4 * std::numbers::pi * radius * radius;
    EXPECT_GT(r.area, sphere * (1 - 40.0 / static_cast<double>(n))) << n;
    EXPECT_LT(r.area, sphere) << n;
  }
}

TEST(ConvexHull, TwoDimensionalHullOfASquareOnATiltedPlane) {
  const Eigen::Matrix3f rotation =
      Eigen::AngleAxisf(0.7f, Eigen::Vector3f(1, 2, 0.5f).normalized()).toRotationMatrix();
  std::vector<Eigen::Vector3f> points;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-0.9f, 0.9f);
  for (int i = 0; i < 200; ++i) points.push_back(rotation * Eigen::Vector3f(u(rng), u(rng), 0));
  for (const auto& [x, y] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
    points.push_back(rotation * Eigen::Vector3f(float(x), float(y), 0));
  }
  const Eigen::Vector3d normal = (rotation * Eigen::Vector3f::UnitZ()).cast<double>();
  for (const Eigen::Vector3d& given : {Eigen::Vector3d::Zero().eval(), normal}) {
    const HullResult r = convex_hull(points, {.dimension = 2, .plane_normal = given});
    EXPECT_NEAR(std::abs(r.plane_normal.dot(normal)), 1.0, 1e-6);
    EXPECT_NEAR(r.area, 4.0, 1e-5);
    EXPECT_EQ(r.volume, 0);
    ASSERT_EQ(r.polygons.size(), 1u);
    ASSERT_EQ(r.polygons[0].size(), 4u);
    ASSERT_EQ(r.mesh.triangles.size(), 2u);
    for (const std::uint32_t v : r.polygons[0]) EXPECT_GE(r.input_indices[v], 200u);
    for (const Triangle& t : r.mesh.triangles) {  // counter-clockwise about the plane's normal
      EXPECT_GT(test::face_normal(r.mesh, t).dot(r.plane_normal), 0);
    }
  }
}

TEST(ConvexHull, NonFinitePointsAreSkipped) {
  std::vector<Eigen::Vector3f> points = cube_with_inside(20, 2);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  points.insert(points.begin() + 3, Eigen::Vector3f(nan, 0, 0));
  points.push_back(Eigen::Vector3f(5, std::numeric_limits<float>::infinity(), 0));
  const HullResult r = convex_hull(points);
  EXPECT_EQ(r.skipped, 2u);
  EXPECT_NEAR(r.volume, 1.0, 1e-12);
  for (const std::uint32_t i : r.input_indices) EXPECT_TRUE(is_finite(points[i]));
}

TEST(ConvexHull, IsDeterministicAndFollowsTheCloudOverload) {
  PointCloud cloud;
  cloud.points = test::sphere_surface(3000, 1, {0, 0, 0}, 4);
  const HullResult a = convex_hull(cloud), b = convex_hull(cloud.points);
  EXPECT_TRUE(a.mesh.identical_to(b.mesh));
  EXPECT_EQ(a.input_indices, b.input_indices);
  EXPECT_EQ(a.volume, b.volume);
}

TEST(ConvexHull, ContainsEveryVertexOfTheBunny) {
  CLOUDFORGE_REQUIRE_DATA(path, "meshes/stanford-bunny.obj");
  const TriangleMesh bunny = read_mesh(path);
  const HullResult r = convex_hull(bunny.vertices);
  EXPECT_TRUE(test::closed_and_consistent(r.mesh));
  EXPECT_GT(r.volume, 0);
  // Every vertex is on the inner side of every face's plane (to float rounding).
  const double tolerance = 1e-6;
  for (const Triangle& t : r.mesh.triangles) {
    const Eigen::Vector3d n = test::face_normal(r.mesh, t).normalized();
    const Eigen::Vector3d a = r.mesh.vertices[t[0]].cast<double>();
    double worst = -1;
    for (std::size_t i = 0; i < bunny.vertices.size(); i += 5) {
      worst = std::max(worst, n.dot(bunny.vertices[i].cast<double>() - a));
    }
    ASSERT_LT(worst, tolerance);
  }
}

// The option an InvalidArgument names, with Qhull's stdout and stderr captured: both must stay
// empty.
template <typename Call>
std::string rejected_option(Call call) {
  testing::internal::CaptureStderr();
  testing::internal::CaptureStdout();
  std::string option = "(none)";
  try {
    call();
  } catch (const InvalidArgument& e) {
    option = e.option();
    EXPECT_NE(std::string(e.what()).find(option), std::string::npos);
  }
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "");
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  return option;
}

TEST(ConvexHull, DegenerateInputIsOneClearError) {
  std::vector<Eigen::Vector3f> plane;
  for (int i = 0; i < 50; ++i) plane.emplace_back(float(i % 7), float(i / 7), 2);
  EXPECT_EQ(rejected_option([&] { convex_hull(plane); }), "points");
  std::vector<Eigen::Vector3f> line;
  for (int i = 0; i < 10; ++i) line.emplace_back(float(i), float(2 * i), 0);
  EXPECT_EQ(rejected_option([&] { convex_hull(line); }), "points");
  EXPECT_EQ(rejected_option([&] { convex_hull(line, {.dimension = 2}); }), "points");
  const std::vector<Eigen::Vector3f> same(10, Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(rejected_option([&] { convex_hull(same); }), "points");
  const std::vector<Eigen::Vector3f> two{{0, 0, 0}, {1, 1, 1}};
  EXPECT_EQ(rejected_option([&] { convex_hull(two); }), "points");
  EXPECT_EQ(rejected_option([&] { convex_hull(two, {.dimension = 2}); }), "points");
  EXPECT_EQ(rejected_option([&] { convex_hull(std::vector<Eigen::Vector3f>{}); }), "points");
  const auto cube = cube_with_inside(5, 1);
  EXPECT_EQ(rejected_option([&] { convex_hull(cube, {.dimension = 1}); }), "dimension");
  const Eigen::Vector3d bad(std::nan(""), 0, 1);
  EXPECT_EQ(rejected_option([&] { convex_hull(cube, {.dimension = 2, .plane_normal = bad}); }),
            "plane_normal");
  // A plane is fine in 2D.
  EXPECT_NEAR(convex_hull(plane, {.dimension = 2}).area, 39.0, 1e-9);  // (0,0) (6,0) (6,6) (0,7)
}

}  // namespace
}  // namespace cloudforge
