#include "cloudforge/features/normals.hpp"

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "features/pca.hpp"
#include "support/shapes.hpp"

namespace cloudforge {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

using test::noisy_sphere;

double angle_deg(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const double c = std::clamp(static_cast<double>(a.normalized().dot(b.normalized())), -1.0, 1.0);
  return std::acos(c) * kDeg;
}

TEST(Normals, TiltedPlaneIsExactAndFlatAndFacesViewpoint) {
  const Eigen::Vector3f n_true = Eigen::Vector3f(1, 2, 3).normalized();
  const Eigen::Vector3f u = n_true.unitOrthogonal(), v = n_true.cross(u);
  PointCloud c = test::plane_grid({5, -3, 2}, u, v, 40, 40, 0.01f, 0.013f);
  c.sensor_pose.translation() = Eigen::Vector3f(5, -3, 2) - 10 * n_true;  // viewer on the -n side
  const NormalsResult r = estimate_normals(c, {.neighborhood = Neighborhood::knn(12)});
  EXPECT_EQ(r.invalid, 0u);
  for (std::size_t i = 0; i < c.size(); ++i) {
    ASSERT_NEAR(r.normals[i].dot(-n_true), 1.0f, 1e-5f) << i;
    ASSERT_LT(r.curvature[i], 1e-6f) << i;
  }
}

TEST(Normals, NoisySphereIsAccurateAndMstOrientsOutward) {
  const PointCloud c = noisy_sphere(20000, 0.002f, 7, {3, -2, 1});
  NormalOptions o{.neighborhood = Neighborhood::knn(30),
                  .orient = NormalOrientation::MinimumSpanningTree};
  const NormalsResult r = estimate_normals(c, o);
  ASSERT_EQ(r.invalid, 0u);
  double sum = 0;
  std::size_t inward = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3f radial = (c.points[i] - Eigen::Vector3f(3, -2, 1)).normalized();
    sum += angle_deg(r.normals[i], radial) > 90 ? 180 - angle_deg(r.normals[i], radial)
                                                : angle_deg(r.normals[i], radial);
    if (r.normals[i].dot(radial) < 0) ++inward;
    ASSERT_NEAR(r.normals[i].norm(), 1.0f, 1e-5f);
  }
  EXPECT_LT(sum / static_cast<double>(c.size()), 2.0);
  EXPECT_EQ(inward, 0u);
  // Curvature of a sphere of radius 1 sampled this densely is small but clearly not zero.
  double curv = 0;
  for (float k : r.curvature) curv += k;
  EXPECT_GT(curv / static_cast<double>(c.size()), 1e-4);
  EXPECT_LT(curv / static_cast<double>(c.size()), 0.05);
}

TEST(Normals, CylinderNormalsAreRadial) {
  const PointCloud c = test::cylinder(200, 60, 0.5f, 0.02f);  // 200 around, 60 along
  const NormalsResult r = estimate_normals(c, {.neighborhood = Neighborhood::within(0.05f),
                                               .orient = NormalOrientation::TowardViewpoint,
                                               .viewpoint = Eigen::Vector3f(0, 0, 0.6f)});
  ASSERT_EQ(r.invalid, 0u);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3f radial(c.points[i].x(), c.points[i].y(), 0);
    if (i % 60 < 3 || i % 60 >= 57) continue;  // the open ends' neighbourhoods are one-sided
    ASSERT_LT(angle_deg(r.normals[i], -radial), 0.5) << i;  // toward the axis (the viewpoint)
  }
}

TEST(Normals, DegenerateNeighbourhoodsGiveFlaggedNaN) {
  PointCloud c;
  for (int i = 0; i < 10; ++i)
    c.points.emplace_back(100.0f + 0.1f * static_cast<float>(i),
                          2.0f * 0.1f * static_cast<float>(i), 5.0f);  // collinear
  for (int i = 0; i < 5; ++i) c.points.emplace_back(-50, -50, -50);    // duplicates
  c.points.emplace_back(1000, 1000, 1000);                             // isolated
  c.points.emplace_back(1000.0f, 1000.5f, 1000.0f);                    // its one neighbour
  c.points.emplace_back(std::nanf(""), 0.0f, 0.0f);                    // not a point
  c.set_unorganized();
  const NormalsResult r = estimate_normals(c, {.neighborhood = Neighborhood::hybrid(10, 1.5f)});
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_FALSE(r.normals[i].allFinite()) << i;
    EXPECT_TRUE(std::isnan(r.curvature[i])) << i;
  }
  EXPECT_EQ(r.invalid, c.size());
  EXPECT_EQ(r.non_finite, 1u);
  EXPECT_EQ(r.degenerate, c.size() - 1);
  // MST orientation leaves NaN alone and does not crash.
  const NormalsResult m = estimate_normals(c, {.neighborhood = Neighborhood::hybrid(10, 1.5f),
                                               .orient = NormalOrientation::MinimumSpanningTree});
  EXPECT_EQ(m.invalid, c.size());
}

TEST(Normals, LargeOffsetThinPatchKeepsAccuracy) {
  // A georeferenced-style patch: 1 km from the origin, 2 cm wide, sampled on a float grid.
  PointCloud c;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-0.01f, 0.01f);
  for (int i = 0; i < 30; ++i) c.points.emplace_back(1000.0f + u(rng), 500.0f + u(rng), 20.0f);
  c.set_unorganized();
  const NormalsResult r = estimate_normals(
      c, {.neighborhood = Neighborhood::knn(30), .orient = NormalOrientation::TowardDirection});
  ASSERT_EQ(r.invalid, 0u);
  EXPECT_LT(angle_deg(r.normals[0], Eigen::Vector3f::UnitZ()), 1e-3);
}

TEST(Normals, EigenSolverMatchesIterativeOnNearDegenerateMatrices) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0, 1);
  double worst = 0;
  for (int t = 0; t < 2000; ++t) {
    const Eigen::Matrix3d q =
        Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
    // lambda0 tiny next to two nearly equal ones: a flat disk-like neighbourhood.
    const double e = std::pow(10.0, -static_cast<double>(t % 12 + 1));
    Eigen::Vector3d d(e * std::abs(g(rng)), 1.0, 1.0 + e * std::abs(g(rng)));
    const Eigen::Matrix3d m = q * d.asDiagonal() * q.transpose();
    const auto r = features::detail::symmetric_eigen(m);
    const Eigen::Vector3d n = r.vectors.col(0);
    const double residual = (m * n - r.values(0) * n).norm();
    worst = std::max(worst, residual);
    EXPECT_NEAR(std::abs(n.dot(q.col(0))), 1.0, 1e-9) << t;
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(Normals, AddNormalsStoresCurvatureField) {
  PointCloud c = noisy_sphere(2000, 0.0f, 5);
  const NormalsResult r = add_normals(c, {.neighborhood = Neighborhood::knn(10)});
  EXPECT_EQ(r.invalid, 0u);
  ASSERT_EQ(c.normals.size(), c.size());
  const Attribute* curv = c.extra.find("curvature");
  ASSERT_NE(curv, nullptr);
  EXPECT_EQ(curv->type, ScalarType::Float32);
  EXPECT_EQ(curv->element_count(), c.size());
  // Sensor at the origin (inside): every normal faces inward.
  for (std::size_t i = 0; i < c.size(); ++i) EXPECT_LT(c.normals[i].dot(c.points[i]), 0) << i;
}

TEST(Normals, RejectsBadOptions) {
  PointCloud c = noisy_sphere(100, 0, 1);
  EXPECT_THROW(estimate_normals(c, {.neighborhood = Neighborhood{0, 0}}), InvalidArgument);
  EXPECT_THROW(estimate_normals(c, {.orient = NormalOrientation::MinimumSpanningTree, .mst_k = 0}),
               InvalidArgument);
}

TEST(Normals, DeterministicAcrossThreadCounts) {
  const PointCloud c = noisy_sphere(30000, 0.01f, 9);
  const NormalOptions o{.neighborhood = Neighborhood::knn(20),
                        .orient = NormalOrientation::MinimumSpanningTree};
  set_thread_limit(1);
  const NormalsResult a = estimate_normals(c, o);
  set_thread_limit(0);
  const NormalsResult b = estimate_normals(c, o);
  ASSERT_EQ(a.normals.size(), b.normals.size());
  for (std::size_t i = 0; i < a.normals.size(); ++i) {
    ASSERT_EQ(a.normals[i], b.normals[i]) << i;
    ASSERT_EQ(a.curvature[i], b.curvature[i]) << i;
  }
}

TEST(OrientNormals, MstGivesOutwardNormalsOnSeparateClosedShapes) {
  PointCloud c = noisy_sphere(8000, 0.001f, 21, {0, 0, 0});
  const PointCloud d = noisy_sphere(4000, 0.001f, 22, {5, 0, -3});
  c.points.insert(c.points.end(), d.points.begin(), d.points.end());
  // A closed box surface (6 faces) too: sharp edges make propagation harder.
  for (int f = 0; f < 6; ++f) {
    for (int i = 0; i < 40; ++i) {
      for (int j = 0; j < 40; ++j) {
        const float s = -0.5f + static_cast<float>(i) / 39, t = -0.5f + static_cast<float>(j) / 39;
        Eigen::Vector3f p = f / 2 == 0   ? Eigen::Vector3f(f % 2 ? 0.5f : -0.5f, s, t)
                            : f / 2 == 1 ? Eigen::Vector3f(s, f % 2 ? 0.5f : -0.5f, t)
                                         : Eigen::Vector3f(s, t, f % 2 ? 0.5f : -0.5f);
        c.points.push_back(p + Eigen::Vector3f(-5, 2, 0));
      }
    }
  }
  c.set_unorganized();
  const NormalsResult r = estimate_normals(
      c, {.neighborhood = Neighborhood::knn(15), .orient = NormalOrientation::None});
  std::vector<Eigen::Vector3f> normals = r.normals;
  orient_normals_mst(c.points, normals, 10);
  std::size_t inward = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3f centre = i < 8000    ? Eigen::Vector3f(0, 0, 0)
                                   : i < 12000 ? Eigen::Vector3f(5, 0, -3)
                                               : Eigen::Vector3f(-5, 2, 0);
    if (normals[i].dot(c.points[i] - centre) < 0) ++inward;
  }
  EXPECT_EQ(inward, 0u);
  EXPECT_THROW(orient_normals_mst(c.points, normals, 0), InvalidArgument);
}

}  // namespace
}  // namespace cloudforge
