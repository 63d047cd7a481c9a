#include "cloudforge/features/principal_curvatures.hpp"

#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/features/normals.hpp"
#include "support/shapes.hpp"

namespace cloudforge {
namespace {

TEST(Curvature, SphereHasEqualCurvaturesOneOverRadius) {
  const PointCloud c = test::sphere_with_normals(20000, 0.5f, 3);  // normals outward
  const PrincipalCurvatures r =
      estimate_principal_curvatures(c, {.neighborhood = Neighborhood::knn(20)});
  EXPECT_EQ(r.invalid, 0u);
  for (std::size_t i = 0; i < c.size(); ++i) {
    ASSERT_NEAR(r.k1[i], 2.0f, 0.02f) << i;
    ASSERT_NEAR(r.k2[i], 2.0f, 0.02f) << i;
  }
}

TEST(Curvature, CylinderK1AroundK2Along) {
  PointCloud c = test::cylinder(300, 80, 0.25f, 0.006f);  // radius 0.25, 300 around, 80 along
  // Estimated (PCA) normals smooth the normal field a little: k1 comes out a few % low.
  PointCloud est = c;
  add_normals(est, {.neighborhood = Neighborhood::knn(16),
                    .orient = NormalOrientation::TowardViewpoint,
                    .viewpoint = Eigen::Vector3f(0, 0, 0.24f)});
  for (auto& nrm : est.normals) nrm = -nrm;  // outward
  const PrincipalCurvatures e =
      estimate_principal_curvatures(est, {.neighborhood = Neighborhood::knn(16)});
  double mean_k1 = 0;
  for (float k : e.k1) mean_k1 += k;
  EXPECT_NEAR(mean_k1 / static_cast<double>(c.size()), 4.0, 0.4);
  for (const auto& p : c.points) c.normals.push_back(Eigen::Vector3f(p.x(), p.y(), 0).normalized());
  set_thread_limit(1);
  const PrincipalCurvatures one =
      estimate_principal_curvatures(c, {.neighborhood = Neighborhood::knn(16)});
  set_thread_limit(0);
  const std::size_t invalid =
      add_principal_curvatures(c, {.neighborhood = Neighborhood::knn(16)}).invalid;
  EXPECT_EQ(invalid, 0u);
  const auto k1 = c.extra.find("k1")->as<float>();
  const auto k2 = c.extra.find("k2")->as<float>();
  EXPECT_EQ(std::memcmp(k1.data(), one.k1.data(), k1.size() * sizeof(float)), 0);
  const Attribute* dir = c.extra.find("k1_direction");
  ASSERT_NE(dir, nullptr);
  ASSERT_EQ(dir->count, 3u);
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (i % 80 < 4 || i % 80 >= 76) continue;  // open ends
    ASSERT_NEAR(k1[i], 4.0f, 0.1f) << i;
    ASSERT_NEAR(k2[i], 0.0f, 0.1f) << i;
    EXPECT_LT(std::abs(dir->get(i, 2)), 0.05) << i;  // k1 goes around, not along the axis
  }
}

TEST(Curvature, PlaneIsFlatAndBadInputThrows) {
  PointCloud c = test::plane_grid({0, 0, 1}, Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitY(), 20,
                                  20, 0.01f, 0.01f, Eigen::Vector3f::UnitZ());
  c.points.emplace_back(5, 5, 5);  // alone: no tangent span
  c.normals.emplace_back(0, 0, 1);
  c.set_unorganized();
  const PrincipalCurvatures r =
      estimate_principal_curvatures(c, {.neighborhood = Neighborhood::within(0.025f)});
  EXPECT_EQ(r.invalid, 1u);
  EXPECT_TRUE(std::isnan(r.k1.back()));
  for (std::size_t i = 0; i + 1 < c.size(); ++i) ASSERT_NEAR(r.k1[i], 0.0f, 1e-4f);
  c.normals.clear();
  EXPECT_THROW(estimate_principal_curvatures(c), InvalidArgument);
}

}  // namespace
}  // namespace cloudforge
