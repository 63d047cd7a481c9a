#include "cloudforge/features/boundary.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"

namespace cloudforge {
namespace {

// A 40 x 40 grid (spacing 1 cm), tilted, normals set exactly.
PointCloud square_patch(int side, bool jitter) {
  const Eigen::Matrix3f r =
      Eigen::AngleAxisf(0.4f, Eigen::Vector3f(1, -1, 0.5f).normalized()).toRotationMatrix();
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> j(-0.002f, 0.002f);
  PointCloud c;
  for (int y = 0; y < side; ++y) {
    for (int x = 0; x < side; ++x) {
      const Eigen::Vector3f p(0.01f * static_cast<float>(x) + (jitter ? j(rng) : 0.0f),
                              0.01f * static_cast<float>(y) + (jitter ? j(rng) : 0.0f), 0);
      c.points.push_back(r * p);
      c.normals.push_back(r * Eigen::Vector3f::UnitZ());
    }
  }
  c.set_unorganized();
  return c;
}

TEST(Boundary, SquarePatchBorderOnly) {
  for (bool jitter : {false, true}) {
    const int side = 40;
    PointCloud c = square_patch(side, jitter);
    const BoundaryResult r = add_boundary(c, {.neighborhood = Neighborhood::within(0.035f)});
    std::size_t wrong = 0;
    for (int y = 0; y < side; ++y) {
      for (int x = 0; x < side; ++x) {
        const bool border = x == 0 || y == 0 || x == side - 1 || y == side - 1;
        if (r.boundary[static_cast<std::size_t>(y * side + x)] != (border ? 1 : 0)) ++wrong;
      }
    }
    EXPECT_EQ(wrong, 0u) << "jitter " << jitter;
    EXPECT_EQ(r.boundary_count, static_cast<std::size_t>(4 * side - 4));
    const Attribute* a = c.extra.find("boundary");
    ASSERT_NE(a, nullptr);
    EXPECT_EQ(a->type, ScalarType::UInt8);
    EXPECT_EQ(a->get(0), 1.0);
    EXPECT_EQ(a->get(static_cast<std::size_t>(side + 1)), 0.0);
  }
}

TEST(Boundary, HoleRimIsBorderAndThresholdMatters) {
  PointCloud c = square_patch(40, false);
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const int x = static_cast<int>(i % 40), y = static_cast<int>(i / 40);
    if ((x - 20) * (x - 20) + (y - 20) * (y - 20) > 25) keep.push_back(i);  // a hole of radius 5
  }
  c = c.select(keep);
  const BoundaryResult r = estimate_boundary(c, {.neighborhood = Neighborhood::within(0.025f)});
  EXPECT_GT(r.boundary_count, static_cast<std::size_t>(4 * 39 + 20));
  const BoundaryResult loose =
      estimate_boundary(c, {.neighborhood = Neighborhood::within(0.025f), .angle_threshold = 3.5});
  EXPECT_LT(loose.boundary_count, 10u);  // only the 4 outer corners have gaps above 200 degrees
  EXPECT_THROW(estimate_boundary(c, {.angle_threshold = 0}), InvalidArgument);
  set_thread_limit(1);
  const BoundaryResult one = estimate_boundary(c, {.neighborhood = Neighborhood::within(0.025f)});
  set_thread_limit(0);
  EXPECT_EQ(one.boundary, r.boundary);
}

TEST(Boundary, InvalidNormalsAreCounted) {
  PointCloud c = square_patch(10, false);
  c.normals[55] = Eigen::Vector3f::Constant(std::nanf(""));
  const BoundaryResult r = estimate_boundary(c, {.neighborhood = Neighborhood::knn(9)});
  EXPECT_EQ(r.invalid, 1u);
  EXPECT_EQ(r.boundary[55], 0);
  c.normals.clear();
  EXPECT_THROW(estimate_boundary(c), InvalidArgument);
}

}  // namespace
}  // namespace cloudforge
