// Alpha hulls: alpha = infinity is the convex hull; a small alpha separates two spheres into two
// closed components and hollows a torus (its tube's area and volume); in 2D it recovers the notch
// of an L; bad options are one clear InvalidArgument.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "cloudforge/core/error.hpp"
#include "cloudforge/mesh/components.hpp"
#include "cloudforge/surface/hulls.hpp"
#include "surface/hull_checks.hpp"

namespace cloudforge {
namespace {

std::vector<Eigen::Vector3f> uniform_box(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<Eigen::Vector3f> p;
  for (std::size_t i = 0; i < n; ++i) p.emplace_back(u(rng), 0.5f * u(rng), 2 * u(rng));
  return p;
}

// n seeded points uniform (by area) on the torus of ring radius R and tube radius r about z.
std::vector<Eigen::Vector3f> torus(std::size_t n, double R, double r, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(0, 2 * std::numbers::pi), keep(0, 1);
  std::vector<Eigen::Vector3f> p;
  while (p.size() < n) {
    const double u = angle(rng), v = angle(rng);
    if (keep(rng) > (R + r * std::cos(v)) / (R + r)) continue;  // area element (R + r cos v)
    p.emplace_back(float((R + r * std::cos(v)) * std::cos(u)),
                   float((R + r * std::cos(v)) * std::sin(u)), float(r * std::sin(v)));
  }
  return p;
}

TEST(AlphaHull, InfiniteAlphaIsTheConvexHull) {
  const auto points = uniform_box(2000, 5);
  for (const int dimension : {3, 2}) {
    const HullResult convex = convex_hull(points, {.dimension = dimension});
    const HullResult alpha = alpha_hull(points, {.alpha = kAlphaInfinity, .dimension = dimension});
    EXPECT_NEAR(alpha.area, convex.area, 1e-9 * convex.area) << dimension;
    EXPECT_NEAR(alpha.volume, convex.volume, 1e-9 * std::max(1.0, convex.volume)) << dimension;
    if (dimension == 3) {
      EXPECT_EQ(alpha.input_indices, convex.input_indices);
    } else {  // the region's triangles use every point; its border, the hull's corners
      ASSERT_EQ(alpha.polygons.size(), 1u);
      std::vector<std::uint32_t> border;
      for (const std::uint32_t v : alpha.polygons[0]) border.push_back(alpha.input_indices[v]);
      std::sort(border.begin(), border.end());
      EXPECT_EQ(border, convex.input_indices);
    }
    EXPECT_EQ(alpha.kept_simplices, alpha.delaunay_simplices);
    EXPECT_GT(alpha.delaunay_simplices, points.size());
  }
  EXPECT_TRUE(test::closed_and_consistent(alpha_hull(points, {.alpha = kAlphaInfinity}).mesh));
}

TEST(AlphaHull, SeparatesTwoSpheres) {
  std::vector<Eigen::Vector3f> points = test::sphere_surface(4000, 1, {0, 0, 0}, 1);
  const auto other = test::sphere_surface(4000, 1, {6, 0, 0}, 2);
  points.insert(points.end(), other.begin(), other.end());
  // Each sphere's tetrahedra have its circumsphere (radius 1); bridges span the gap of 4.
  const HullResult r = alpha_hull(points, {.alpha = 1.5});
  const MeshComponents parts = connected_components(r.mesh);
  ASSERT_EQ(parts.count(), 2u);
  const double sphere = 4 * std::numbers::pi, ball = 4.0 / 3.0 * std::numbers::pi;
  EXPECT_NEAR(parts.areas[0], sphere, 0.01 * sphere);
  EXPECT_NEAR(parts.areas[1], sphere, 0.01 * sphere);
  EXPECT_NEAR(r.volume, 2 * ball, 0.01 * 2 * ball);
  EXPECT_TRUE(test::closed_and_consistent(r.mesh));
  EXPECT_LT(r.kept_simplices, r.delaunay_simplices);
  const HullResult convex = convex_hull(points);
  EXPECT_GT(convex.volume, 2.5 * r.volume);  // the convex hull bridges them: 4/3 pi + 6 pi
}

TEST(AlphaHull, HollowsATorus) {
  const double R = 2, r = 0.5;
  const auto points = torus(8000, R, r, 3);
  // Tube tetrahedra have circumradii near r; those across the hole, R - r = 1.5 or more.
  const HullResult hull = alpha_hull(points, {.alpha = 0.8});
  const double area = 4 * std::numbers::pi * std::numbers::pi * R * r;
  const double volume = 2 * std::numbers::pi * std::numbers::pi * R * r * r;
  EXPECT_NEAR(hull.area, area, 0.03 * area);
  EXPECT_NEAR(hull.volume, volume, 0.03 * volume);
  EXPECT_EQ(connected_components(hull.mesh).count(), 1u);
  // Outward: the faces point away from the tube's axis circle.
  std::size_t outward = 0;
  for (const Triangle& t : hull.mesh.triangles) {
    const Eigen::Vector3d c = test::face_centroid(hull.mesh, t);
    const Eigen::Vector3d axis = R * Eigen::Vector3d(c.x(), c.y(), 0).normalized();
    outward += test::face_normal(hull.mesh, t).dot(c - axis) > 0;
  }
  EXPECT_GT(outward, 0.99 * static_cast<double>(hull.mesh.triangles.size()));
}

TEST(AlphaHull, SheetsKeepAOneLayerSurface) {
  // Points on a sphere: every tetrahedron has radius 1, so alpha 0.2 keeps none; the sheets are
  // the Delaunay triangles of radius <= 0.2: the surface (and, as PCL's, whatever small faces
  // Qhull's triangulation of the near-cospherical points puts inside).
  const auto points = test::sphere_surface(4000, 1, {0, 0, 0}, 9);
  const HullResult bare = alpha_hull(points, {.alpha = 0.2});
  EXPECT_EQ(bare.kept_simplices, 0u);
  EXPECT_TRUE(bare.mesh.triangles.empty());
  const HullResult sheets = alpha_hull(points, {.alpha = 0.2, .include_sheets = true});
  EXPECT_EQ(sheets.volume, 0);
  EXPECT_GT(sheets.area, 0.98 * 4 * std::numbers::pi);
  EXPECT_EQ(sheets.mesh.vertices.size(), points.size());
  for (const Triangle& t : sheets.mesh.triangles) {
    const Eigen::Vector3d a = sheets.mesh.vertices[t[0]].cast<double>(),
                          b = sheets.mesh.vertices[t[1]].cast<double>(),
                          c = sheets.mesh.vertices[t[2]].cast<double>();
    const double radius =
        (b - a).norm() * (c - b).norm() * (a - c).norm() / (2 * (b - a).cross(c - a).norm());
    ASSERT_LE(radius, 0.2 * (1 + 1e-6));
  }
  // Sheets only add faces: the torus's tube keeps its closed boundary among them.
  const auto ring = torus(3000, 2, 0.5, 4);
  const HullResult closed = alpha_hull(ring, {.alpha = 0.8});
  const HullResult more = alpha_hull(ring, {.alpha = 0.8, .include_sheets = true});
  EXPECT_GE(more.mesh.triangles.size(), closed.mesh.triangles.size());
  EXPECT_GE(more.area, closed.area);
  EXPECT_EQ(more.volume, closed.volume);
}

// Whether (x, y) is inside the polygon `loop` of mesh vertices (even-odd rule on their x, y).
bool inside(const HullResult& h, const std::vector<std::uint32_t>& loop, double x, double y) {
  bool in = false;
  for (std::size_t i = 0, j = loop.size() - 1; i < loop.size(); j = i++) {
    const Eigen::Vector3f &a = h.mesh.vertices[loop[i]], &b = h.mesh.vertices[loop[j]];
    if ((a.y() > y) != (b.y() > y) && x < (b.x() - a.x()) * (y - a.y()) / (b.y() - a.y()) + a.x()) {
      in = !in;
    }
  }
  return in;
}

TEST(AlphaHull, TwoDimensionalHullRecoversTheNotchOfAnL) {
  // An L of grid points 0.1 apart: [0, 2]^2 without (1, 2]^2; area 3, its convex hull's 3.5.
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i <= 20; ++i) {
    for (int j = 0; j <= 20; ++j) {
      if (i > 10 && j > 10) continue;
      points.emplace_back(0.1f * float(i), 0.1f * float(j), 0.0f);
    }
  }
  const HullResult convex = convex_hull(points, {.dimension = 2});
  EXPECT_NEAR(convex.area, 3.5, 1e-5);
  const HullResult r = alpha_hull(points, {.alpha = 0.1, .dimension = 2});
  EXPECT_NEAR(std::abs(r.plane_normal.z()), 1.0, 1e-9);
  EXPECT_NEAR(r.area, 3.0, 0.01);  // the grid cells, plus half the cell at the inner corner
  ASSERT_EQ(r.polygons.size(), 1u);
  const auto& loop = r.polygons[0];
  EXPECT_GE(loop.size(), 78u);  // the L's border has 80 grid points; the corner cut drops one
  EXPECT_TRUE(inside(r, loop, 0.5, 1.5));
  EXPECT_TRUE(inside(r, loop, 1.5, 0.5));
  EXPECT_FALSE(inside(r, loop, 1.5, 1.5)) << "the notch is filled";
  EXPECT_FALSE(inside(r, loop, 1.15, 1.15));
  // Counter-clockwise about the normal: the signed area of the loop has the region's sign.
  double twice = 0;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const Eigen::Vector3f &a = r.mesh.vertices[loop[i]],
                          &b = r.mesh.vertices[loop[(i + 1) % loop.size()]];
    twice += double(a.x()) * b.y() - double(b.x()) * a.y();
  }
  EXPECT_NEAR(twice / 2 * r.plane_normal.z(), r.area, 1e-5);
}

TEST(AlphaHull, TwoDimensionalRingHasAHoleLoop) {
  std::vector<Eigen::Vector3f> points;
  for (int i = -20; i <= 20; ++i) {
    for (int j = -20; j <= 20; ++j) {
      const double d = std::hypot(i, j) / 20;
      if (d <= 1 && d >= 0.5) points.emplace_back(0.05f * float(i), 0.05f * float(j), 1.0f);
    }
  }
  const HullResult r = alpha_hull(points, {.alpha = 0.06, .dimension = 2});
  ASSERT_EQ(r.polygons.size(), 2u);  // the outer border and the hole
  // The grid cells inside the annulus: its area less about half a spacing along both borders.
  const double ring = std::numbers::pi * (1 - 0.25), border = 2 * std::numbers::pi * 1.5;
  EXPECT_LT(r.area, ring);
  EXPECT_GT(r.area, ring - border * 0.05);
}

TEST(AlphaHull, BadOptionsAreOneClearError) {
  const auto points = uniform_box(50, 1);
  for (const double alpha : {0.0, -1.0, std::nan("")}) {
    try {
      alpha_hull(points, {.alpha = alpha});
      ADD_FAILURE() << alpha;
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(e.option(), "alpha");
    }
  }
  EXPECT_THROW(alpha_hull(points, {.alpha = 1, .dimension = 0}), InvalidArgument);
  std::vector<Eigen::Vector3f> flat;
  for (int i = 0; i < 30; ++i) flat.emplace_back(float(i % 5), float(i / 5), 0);
  testing::internal::CaptureStderr();
  EXPECT_THROW(alpha_hull(flat, {.alpha = 1}), InvalidArgument);
  EXPECT_THROW(alpha_hull(std::vector<Eigen::Vector3f>(3), {.alpha = 1}), InvalidArgument);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  EXPECT_GT(alpha_hull(flat, {.alpha = 1, .dimension = 2}).area, 0);
}

}  // namespace
}  // namespace cloudforge
