// The triangle BVH against brute force over every triangle (with reference formulas of its own:
// ray-plane intersection plus an inside test, plane projection or the nearest edge point), on an
// analytic sphere and the Stanford bunny, and the point-triangle regions in closed form.
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/obj/obj.hpp"
#include "cloudforge/search/triangle_bvh.hpp"
#include "support/meshes.hpp"
#include "support/shapes.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;
using Eigen::Vector3d;

namespace {

struct Corners {
  Vector3d a, b, c;
};

Corners corners(const TriangleMesh& m, std::size_t t) {
  const Triangle& f = m.triangles[t];
  return {m.vertices[f[0]].cast<double>(), m.vertices[f[1]].cast<double>(),
          m.vertices[f[2]].cast<double>()};
}

// Whether p (in the triangle's plane) is inside, up to a relative slack.
bool inside(const Corners& k, const Vector3d& n, const Vector3d& p) {
  const double slack = -1e-9 * n.squaredNorm();
  return (k.b - k.a).cross(p - k.a).dot(n) >= slack && (k.c - k.b).cross(p - k.b).dot(n) >= slack &&
         (k.a - k.c).cross(p - k.c).dot(n) >= slack;
}

// Nearest t > 0 over every triangle, or infinity.
double brute_ray(const TriangleMesh& m, const Vector3d& o, const Vector3d& d) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const Corners k = corners(m, t);
    const Vector3d n = (k.b - k.a).cross(k.c - k.a);
    const double denom = n.dot(d);
    if (n.squaredNorm() == 0 || denom == 0) continue;
    const double s = n.dot(k.a - o) / denom;
    if (s > 0 && s < best && inside(k, n, o + s * d)) best = s;
  }
  return best;
}

Vector3d segment_point(const Vector3d& p, const Vector3d& a, const Vector3d& b) {
  const double s = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
  return a + s * (b - a);
}

double brute_distance2(const TriangleMesh& m, const Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const Corners k = corners(m, t);
    const Vector3d n = (k.b - k.a).cross(k.c - k.a);
    if (n.squaredNorm() == 0) continue;
    const Vector3d projected = p - n * (n.dot(p - k.a) / n.squaredNorm());
    double d2 = (p - projected).squaredNorm();
    if (!inside(k, n, projected)) {
      d2 = std::min({(p - segment_point(p, k.a, k.b)).squaredNorm(),
                     (p - segment_point(p, k.b, k.c)).squaredNorm(),
                     (p - segment_point(p, k.c, k.a)).squaredNorm()});
    }
    best = std::min(best, d2);
  }
  return best;
}

// Random rays (from outside and from inside the box) and points around it, against brute force.
void expect_matches_brute_force(const TriangleMesh& mesh, int rays, std::uint32_t seed) {
  const TriangleBvh bvh(mesh);
  Eigen::AlignedBox3d box;
  for (const auto& v : mesh.vertices) box.extend(v.cast<double>());
  const double diag = box.diagonal().norm();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> g(0, 1);
  const auto in_box = [&] {
    return Vector3d(box.min() + box.diagonal().cwiseProduct(Vector3d(u(rng), u(rng), u(rng))));
  };
  int hits = 0;
  for (int i = 0; i < rays; ++i) {
    const Vector3d out = box.center() + diag * Vector3d(g(rng), g(rng), g(rng)).normalized();
    const Vector3d o = i % 3 == 0 ? in_box() : out;
    const Vector3d d = (in_box() - o) * (0.5 + u(rng));  // not unit length
    const double expected = brute_ray(mesh, o, d);
    const std::optional<RayHit> hit = bvh.intersect(o, d);
    ASSERT_EQ(hit.has_value(), std::isfinite(expected)) << "ray " << i;
    if (!hit) continue;
    ++hits;
    EXPECT_NEAR(hit->t, expected, 1e-9 * (1 + expected)) << "ray " << i;
    // The reported triangle, normal and barycentrics describe the same point.
    const Corners k = corners(mesh, hit->triangle);
    const Vector3d at = (1 - hit->u - hit->v) * k.a + hit->u * k.b + hit->v * k.c;
    EXPECT_LT((at - (o + hit->t * d)).norm(), 1e-9 * diag);
    EXPECT_NEAR(hit->normal.dot((k.b - k.a).cross(k.c - k.a).normalized()), 1.0, 1e-12);
    // A shorter t_max cuts the hit off.
    EXPECT_FALSE(bvh.intersect(o, d, 0.999 * hit->t).has_value());
  }
  EXPECT_GT(hits, rays / 4);
  for (int i = 0; i < rays; ++i) {
    const Vector3d p = box.center() + 0.8 * diag * Vector3d(g(rng), g(rng), g(rng));
    const ClosestPoint c = bvh.closest_point(p);
    const double expected = brute_distance2(mesh, p);
    EXPECT_NEAR(c.squared_distance, expected, 1e-12 * (diag * diag + expected)) << "point " << i;
    EXPECT_NEAR((c.point - p).squaredNorm(), c.squared_distance, 1e-12 * diag * diag);
    const Corners k = corners(mesh, c.triangle);
    EXPECT_LT((closest_point_on_triangle(c.point, k.a, k.b, k.c) - c.point).norm(), 1e-9 * diag);
  }
}

}  // namespace

TEST(TriangleBvh, MatchesBruteForceOnAnIcosphere) {
  const TriangleMesh sphere = test::icosphere(3, 0.7f);
  EXPECT_EQ(TriangleBvh(sphere).size(), 1280u);
  expect_matches_brute_force(sphere, 400, 11);
}

TEST(TriangleBvh, MatchesBruteForceOnTheBunny) {
  CLOUDFORGE_REQUIRE_DATA(path, "meshes/stanford-bunny.obj");
  const TriangleMesh bunny = read_obj(path);
  ASSERT_GT(bunny.triangles.size(), 60000u);
  EXPECT_GT(TriangleBvh(bunny).size(), bunny.triangles.size() - 10);
  expect_matches_brute_force(bunny, 150, 12);
}

TEST(TriangleBvh, ClosestPointRegionsOfOneTriangle) {
  const Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  const auto at = [&](const Vector3d& p) { return closest_point_on_triangle(p, a, b, c); };
  EXPECT_TRUE(at({-1, -1, 1}).isApprox(a));
  EXPECT_TRUE(at({2, -0.5, 0.3}).isApprox(b));
  EXPECT_TRUE(at({0, 3, 0}).isApprox(c));
  EXPECT_TRUE(at({0.5, -1, 2}).isApprox(Vector3d(0.5, 0, 0)));        // edge ab
  EXPECT_TRUE(at({-1, 0.5, -3}).isApprox(Vector3d(0, 0.5, 0)));       // edge ca
  EXPECT_TRUE(at({1, 1, 5}).isApprox(Vector3d(0.5, 0.5, 0)));         // edge bc
  EXPECT_TRUE(at({0.2, 0.3, -0.7}).isApprox(Vector3d(0.2, 0.3, 0)));  // face
  // Collinear corners: the nearest point of the segment they span.
  EXPECT_TRUE(
      closest_point_on_triangle({0.5, 1, 0}, a, b, {2, 0, 0}).isApprox(Vector3d(0.5, 0, 0)));
}

TEST(TriangleBvh, NormalsFollowTheWindingAndTMaxBounds) {
  const TriangleMesh cube = test::box_mesh({-0.5f, -0.5f, -0.5f}, {0.5f, 0.5f, 0.5f});
  const TriangleBvh bvh(cube);
  const auto from_above = bvh.intersect({0.1, 0.2, 3}, {0, 0, -1});
  ASSERT_TRUE(from_above);
  EXPECT_DOUBLE_EQ(from_above->t, 2.5);
  EXPECT_TRUE(from_above->normal.isApprox(Vector3d(0, 0, 1)));
  // From inside the top face is a back face: its normal still points out (+z), along the ray.
  const auto from_inside = bvh.intersect({0.1, 0.2, 0}, {0, 0, 2});
  ASSERT_TRUE(from_inside);
  EXPECT_DOUBLE_EQ(from_inside->t, 0.25);
  EXPECT_TRUE(from_inside->normal.isApprox(Vector3d(0, 0, 1)));
  EXPECT_FALSE(bvh.intersect({0.1, 0.2, 3}, {0, 0, -1}, 2.4));
  EXPECT_FALSE(bvh.intersect({0.1, 0.2, 3}, {0, 0, 1}));  // pointing away
  EXPECT_FALSE(bvh.intersect({2, 2, 3}, {0, 0, -1}));     // passing beside
  // Through the diagonal both triangles of the top face are hit at once: the lower index wins.
  const auto diagonal = bvh.intersect({0.25, 0.25, 3}, {0, 0, -1});
  ASSERT_TRUE(diagonal);
  EXPECT_EQ(diagonal->triangle, 2u);
  const ClosestPoint inner = bvh.closest_point({0.1, 0.05, 0.2});
  EXPECT_NEAR(inner.squared_distance, 0.3 * 0.3, 1e-12);
  EXPECT_TRUE(inner.point.isApprox(Vector3d(0.1, 0.05, 0.5)));
  const ClosestPoint corner = bvh.closest_point({1.5, 1.5, 1.5});
  EXPECT_NEAR(corner.squared_distance, 3.0, 1e-12);
}

TEST(TriangleBvh, SkipsDegenerateTrianglesAndRefusesBadMeshes) {
  TriangleMesh m = test::unit_square_mesh();
  m.vertices.emplace_back(2.0f, 0.0f, 0.0f);
  m.triangles.push_back({0, 1, 4});  // collinear
  m.triangles.push_back({2, 2, 3});  // repeated corner
  const TriangleBvh bvh(m);
  EXPECT_EQ(bvh.size(), 2u);
  const auto hit = bvh.intersect({0.5, 0.0, 1.0}, {0, 0, -1});
  ASSERT_TRUE(hit);
  EXPECT_LT(hit->triangle, 2u);
  EXPECT_NEAR(bvh.closest_point({1.5, 0, 0}).squared_distance, 0.25, 1e-12);

  EXPECT_THROW(TriangleBvh(TriangleMesh{}), InvalidArgument);
  TriangleMesh only_degenerate;
  only_degenerate.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  only_degenerate.triangles = {{0, 1, 2}};
  EXPECT_THROW(TriangleBvh{only_degenerate}, InvalidArgument);
  TriangleMesh bad_index = test::unit_square_mesh();
  bad_index.triangles.push_back({0, 1, 9});
  EXPECT_THROW(TriangleBvh{bad_index}, InvalidArgument);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(bvh.intersect({0, 0, 1}, {0, 0, 0}), InvalidArgument);
  EXPECT_THROW(bvh.intersect({nan, 0, 1}, {0, 0, -1}), InvalidArgument);
  EXPECT_THROW(bvh.closest_point({0, nan, 0}), InvalidArgument);
}
