// 2.5D Delaunay against height fields whose area is known (a quadrature of the exact surface
// element): vertices are the input points, every point is used, faces look up; max_edge_length
// opens a hole; the fitted plane and a given axis triangulate tilted and vertical data; bad
// input is one clear InvalidArgument with nothing printed.
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "cloudforge/core/error.hpp"
#include "cloudforge/surface/delaunay_2d5.hpp"
#include "surface/hull_checks.hpp"

namespace cloudforge {
namespace {

constexpr double kAmplitude = 0.5;
double height(double x, double y) {
  return kAmplitude * std::sin(x) * std::cos(y);
}

// The area of z = height(x, y) over [0, pi]^2: the midpoint rule on sqrt(1 + zx^2 + zy^2).
double height_field_area() {
  const int n = 2000;
  const double h = std::numbers::pi / n;
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double x = (i + 0.5) * h, y = (j + 0.5) * h;
      const double zx = kAmplitude * std::cos(x) * std::cos(y);
      const double zy = -kAmplitude * std::sin(x) * std::sin(y);
      sum += std::sqrt(1 + zx * zx + zy * zy);
    }
  }
  return sum * h * h;
}

// A jittered cells x cells grid over [0, pi]^2 on the height field, border points on the border.
std::vector<Eigen::Vector3f> height_field(int cells, std::uint32_t seed) {
  std::mt19937 rng(seed);
  const double h = std::numbers::pi / cells;
  std::uniform_real_distribution<double> jitter(-0.3 * h, 0.3 * h);
  std::vector<Eigen::Vector3f> p;
  for (int i = 0; i <= cells; ++i) {
    for (int j = 0; j <= cells; ++j) {
      const double x = i * h + (i > 0 && i < cells ? jitter(rng) : 0);
      const double y = j * h + (j > 0 && j < cells ? jitter(rng) : 0);
      p.emplace_back(float(x), float(y), float(height(x, y)));
    }
  }
  return p;
}

double mesh_area(const TriangleMesh& m) {
  double sum = 0;
  for (const Triangle& t : m.triangles) sum += test::face_normal(m, t).norm() / 2;
  return sum;
}

TEST(Delaunay2d5, HeightFieldAreaVerticesAndWinding) {
  const auto points = height_field(60, 1);
  const Delaunay2d5Result r = delaunay_2d5(points);
  ASSERT_EQ(r.mesh.vertices.size(), points.size());
  EXPECT_EQ(r.mesh.vertices, points);
  EXPECT_EQ(r.unused, 0u);
  EXPECT_EQ(r.mesh.triangles.size(), 2u * 60 * 60);  // a convex square: 2 V - 2 - border
  const double area = height_field_area();
  EXPECT_NEAR(mesh_area(r.mesh), area, 0.002 * area);
  for (const Triangle& t : r.mesh.triangles) EXPECT_GT(test::face_normal(r.mesh, t).z(), 0);
  EXPECT_EQ(r.up, Eigen::Vector3d::UnitZ());
}

TEST(Delaunay2d5, ARegularGridIsTriangulatedWithoutSlivers) {
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i <= 30; ++i) {
    for (int j = 0; j <= 20; ++j) points.emplace_back(0.1f * float(i), 0.1f * float(j), 0.0f);
  }
  const Delaunay2d5Result r = delaunay_2d5(points);
  EXPECT_EQ(r.mesh.triangles.size(), 2u * 30 * 20);
  EXPECT_NEAR(mesh_area(r.mesh), 6.0, 1e-5);
  EXPECT_EQ(r.unused, 0u);
}

// The hostile review's cases: one far outlier must not make the rest look flat (the sliver test
// is per triangle), and a tiny edge limit drops everything rather than underflowing to none.
TEST(Delaunay2d5, AFarOutlierLeavesTheOtherTrianglesAndATinyLimitDropsAll) {
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i <= 30; ++i) {
    for (int j = 0; j <= 20; ++j) points.emplace_back(0.1f * float(i), 0.1f * float(j), 0.0f);
  }
  points.emplace_back(1.55f, 1.05f, 1e4f);  // inside one grid square, far up
  const Delaunay2d5Result r = delaunay_2d5(points);
  EXPECT_EQ(r.degenerate_triangles, 0u);
  EXPECT_EQ(r.mesh.triangles.size(), 2u * 30 * 20 + 2);  // the square split in 4, not 2
  const Delaunay2d5Result none = delaunay_2d5(points, {.max_edge_length = 1e-300});
  EXPECT_TRUE(none.mesh.triangles.empty());
}

TEST(Delaunay2d5, MaxEdgeLengthOpensAHole) {
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i <= 50; ++i) {
    for (int j = 0; j <= 50; ++j) {
      const float x = 0.02f * float(i), y = 0.02f * float(j);
      if (std::hypot(x - 0.5f, y - 0.5f) < 0.2f) continue;
      points.emplace_back(x, y, 0.1f * x);
    }
  }
  const auto nearest_centroid = [](const TriangleMesh& m) {
    double d = 1e9;
    for (const Triangle& t : m.triangles) {
      const Eigen::Vector3d c = test::face_centroid(m, t);
      d = std::min(d, std::hypot(c.x() - 0.5, c.y() - 0.5));
    }
    return d;
  };
  const Delaunay2d5Result all = delaunay_2d5(points);
  EXPECT_LT(nearest_centroid(all.mesh), 0.1);
  EXPECT_EQ(all.long_triangles, 0u);
  const Delaunay2d5Result cut = delaunay_2d5(points, {.max_edge_length = 0.05});
  EXPECT_GT(nearest_centroid(cut.mesh), 0.17);
  EXPECT_GT(cut.long_triangles, 0u);
  EXPECT_EQ(cut.long_triangles + cut.mesh.triangles.size(), all.mesh.triangles.size());
  const double slope = std::sqrt(1 + 0.01), hole = std::numbers::pi * 0.04;
  EXPECT_NEAR(mesh_area(cut.mesh), (1 - hole) * slope, 0.01);
  EXPECT_EQ(cut.unused, 0u);
}

TEST(Delaunay2d5, FittedPlaneAndGivenAxisFollowTheData) {
  // Symmetric about the square's centre, so the least-squares plane is z = constant.
  std::vector<Eigen::Vector3f> flat = height_field(30, 2);
  for (auto& p : flat) p.z() = 0.05f * std::sin(p.x()) * std::sin(p.y());
  const Delaunay2d5Result reference = delaunay_2d5(flat);
  const Eigen::Matrix3f tilt =
      Eigen::AngleAxisf(0.4f, Eigen::Vector3f(1, -1, 0).normalized()).toRotationMatrix();
  std::vector<Eigen::Vector3f> tilted, wall;
  for (const auto& p : flat) {
    tilted.push_back(tilt * p + Eigen::Vector3f(100, 200, 30));
    wall.emplace_back(p.z(), p.x(), p.y());  // a height field along x
  }
  const Delaunay2d5Result fitted = delaunay_2d5(tilted, {.up = Eigen::Vector3d::Zero()});
  EXPECT_GT(fitted.up.dot((tilt * Eigen::Vector3f::UnitZ()).cast<double>()), 0.99);
  EXPECT_EQ(fitted.mesh.triangles.size(), reference.mesh.triangles.size());
  EXPECT_NEAR(mesh_area(fitted.mesh), mesh_area(reference.mesh), 1e-3);
  const Delaunay2d5Result along_x = delaunay_2d5(wall, {.up = Eigen::Vector3d(2, 0, 0)});
  EXPECT_EQ(along_x.up, Eigen::Vector3d::UnitX());
  EXPECT_EQ(along_x.mesh.triangles.size(), reference.mesh.triangles.size());
  for (const Triangle& t : along_x.mesh.triangles) {
    EXPECT_GT(test::face_normal(along_x.mesh, t).x(), 0);
  }
}

TEST(Delaunay2d5, DuplicatesAndNonFinitePointsAreLeftOut) {
  PointCloud cloud;
  cloud.points = height_field(10, 3);
  const std::size_t n = cloud.size();
  cloud.points.push_back(cloud.points[17] + Eigen::Vector3f(0, 0, 1));  // same xy, other z
  cloud.points.push_back(Eigen::Vector3f(std::numeric_limits<float>::quiet_NaN(), 0, 0));
  cloud.colors.assign(cloud.size(), Rgb8{1, 2, 3});
  const Delaunay2d5Result r = delaunay_2d5(cloud);
  EXPECT_EQ(r.mesh.vertices.size(), n + 2);
  EXPECT_EQ(r.mesh.vertex_colors.size(), n + 2);
  EXPECT_EQ(r.skipped, 1u);
  EXPECT_EQ(r.unused, 1u);
  EXPECT_EQ(r.mesh.triangles.size(), 2u * 10 * 10);
  for (const Triangle& t : r.mesh.triangles) {
    for (const std::uint32_t v : t) EXPECT_LT(v, n + 1);
  }
  EXPECT_TRUE(delaunay_2d5(cloud).mesh.identical_to(r.mesh));  // deterministic
}

TEST(Delaunay2d5, BadInputIsOneClearError) {
  const auto expect_rejected = [](const std::vector<Eigen::Vector3f>& points,
                                  const Delaunay2d5Options& options, const std::string& option) {
    testing::internal::CaptureStderr();
    testing::internal::CaptureStdout();
    try {
      delaunay_2d5(points, options);
      ADD_FAILURE() << "accepted, expected an error naming " << option;
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(e.option(), option) << e.what();
    }
    EXPECT_EQ(testing::internal::GetCapturedStdout(), "");
    EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  };
  const auto grid = height_field(4, 1);
  expect_rejected({{0, 0, 0}, {1, 0, 0}}, {}, "points");
  std::vector<Eigen::Vector3f> line;
  for (int i = 0; i < 10; ++i) line.emplace_back(float(i), float(i), float(i * i));
  expect_rejected(line, {}, "points");
  expect_rejected(std::vector<Eigen::Vector3f>(5, Eigen::Vector3f(1, 1, 1)), {}, "points");
  expect_rejected(grid, {.max_edge_length = -1}, "max_edge_length");
  expect_rejected(grid, {.max_edge_length = std::nan("")}, "max_edge_length");
  expect_rejected(grid, {.up = Eigen::Vector3d(0, std::nan(""), 1)}, "up");
}

}  // namespace
}  // namespace cloudforge
