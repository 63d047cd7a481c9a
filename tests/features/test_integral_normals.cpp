#include "cloudforge/features/integral_normals.hpp"

#include <cmath>
#include <cstring>
#include <functional>
#include <random>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"

namespace cloudforge {
namespace {

constexpr std::uint32_t kW = 160, kH = 120;
constexpr float kF = 150, kCx = 80, kCy = 60;

// Ray-casts a depth image: depth_of(ray) gives the distance along z (or NaN for no hit).
PointCloud render(
    const std::function<float(const Eigen::Vector3f&, std::uint32_t, std::uint32_t)>& depth_of) {
  PointCloud c;
  c.width = kW;
  c.height = kH;
  for (std::uint32_t v = 0; v < kH; ++v) {
    for (std::uint32_t u = 0; u < kW; ++u) {
      const Eigen::Vector3f ray((static_cast<float>(u) - kCx) / kF,
                                (static_cast<float>(v) - kCy) / kF, 1);
      c.points.push_back(ray * depth_of(ray, u, v));
    }
  }
  return c;
}

// Depth along z of the plane n . X = d seen along `ray`.
float plane_depth(const Eigen::Vector3f& ray, const Eigen::Vector3f& n, float d) {
  return d / n.dot(ray);
}

double angle_deg(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  return std::acos(std::clamp(static_cast<double>(a.dot(b)), -1.0, 1.0)) * 180.0 / 3.14159265358979;
}

const IntegralNormalMethod kMethods[] = {
    IntegralNormalMethod::CovarianceMatrix, IntegralNormalMethod::Average3DGradient,
    IntegralNormalMethod::AverageDepthChange, IntegralNormalMethod::Simple3DGradient};

TEST(IntegralNormals, TiltedPlaneEveryMethod) {
  const Eigen::Vector3f n = Eigen::Vector3f(0.3f, -0.2f, -1).normalized();  // faces the camera
  const PointCloud c = render([&](const Eigen::Vector3f& ray, auto, auto) {
    return plane_depth(ray, n, -2.0f * std::abs(n.z()));
  });
  for (const auto m : kMethods) {
    const NormalsResult r = estimate_integral_normals(c, {.method = m, .smoothing_size = 5});
    std::size_t good = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!r.normals[i].allFinite()) continue;
      ++good;
      ASSERT_LT(angle_deg(r.normals[i], n), 0.05) << static_cast<int>(m) << " pixel " << i;
    }
    EXPECT_GT(good, c.size() * 9 / 10) << static_cast<int>(m);
    EXPECT_EQ(r.invalid, c.size() - good);
  }
}

TEST(IntegralNormals, StepDoesNotSmear) {
  // Left half at z = 1, right half at z = 1.5: a depth jump, both facing the camera.
  const PointCloud c = render([](const Eigen::Vector3f&, std::uint32_t u, std::uint32_t) {
    return u < kW / 2 ? 1.0f : 1.5f;
  });
  for (const auto m : kMethods) {
    const NormalsResult r = estimate_integral_normals(c, {.method = m, .smoothing_size = 8});
    std::size_t good = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!r.normals[i].allFinite()) continue;
      ++good;
      ASSERT_LT(angle_deg(r.normals[i], -Eigen::Vector3f::UnitZ()), 0.01)
          << static_cast<int>(m) << " pixel " << i;
    }
    EXPECT_GT(good, c.size() * 3 / 4) << static_cast<int>(m);
    // Pixels right next to the step: NaN (edge) or correct, never tilted.
    EXPECT_FALSE(r.normals[60 * kW + kW / 2].allFinite());
    EXPECT_TRUE(r.normals[60 * kW + kW / 2 - 4].allFinite());
  }
  // A minimum window leaves a wider NaN band along the step instead of small-window normals.
  const NormalsResult wide =
      estimate_integral_normals(c, {.smoothing_size = 8, .min_smoothing_size = 4});
  EXPECT_FALSE(wide.normals[60 * kW + kW / 2 - 4].allFinite());
  EXPECT_TRUE(wide.normals[60 * kW + kW / 2 - 6].allFinite());
  EXPECT_GT(wide.invalid, estimate_integral_normals(c, {.smoothing_size = 8}).invalid);
  // Without edge detection the windows straddle the step and tilt (the test can fail).
  const NormalsResult smear =
      estimate_integral_normals(c, {.smoothing_size = 8, .max_depth_change_factor = 10});
  EXPECT_GT(angle_deg(smear.normals[60 * kW + kW / 2 - 4], -Eigen::Vector3f::UnitZ()), 5.0);
}

TEST(IntegralNormals, HolesAndCylinderAndDeterminism) {
  // A cylinder of radius 0.3 along y at z = 1.2 in front of a wall at z = 2; random holes.
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u01(0, 1);
  std::vector<std::uint8_t> hole(kW * kH);
  for (auto& hv : hole) hv = u01(rng) < 0.05f ? 1 : 0;
  const PointCloud c = render([&](const Eigen::Vector3f& ray, std::uint32_t u, std::uint32_t v) {
    if (hole[v * kW + u]) return std::nanf("");
    // |(t ray).xz - (0, 1.2)| = 0.3
    const float a = ray.x() * ray.x() + 1, b = -2 * 1.2f, cc = 1.2f * 1.2f - 0.09f;
    const float disc = b * b - 4 * a * cc;
    if (disc >= 0) return (-b - std::sqrt(disc)) / (2 * a);
    return 2.0f;
  });
  set_thread_limit(1);
  const NormalsResult one = estimate_integral_normals(c, {.smoothing_size = 4});
  set_thread_limit(0);
  const NormalsResult r = estimate_integral_normals(c, {.smoothing_size = 4});
  ASSERT_EQ(one.normals.size(), r.normals.size());
  EXPECT_EQ(
      std::memcmp(one.normals.data(), r.normals.data(), r.normals.size() * sizeof(Eigen::Vector3f)),
      0);
  std::size_t holes = 0, cyl = 0;
  double cyl_err = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (hole[i]) {
      ++holes;
      ASSERT_FALSE(r.normals[i].allFinite());
      continue;
    }
    if (!r.normals[i].allFinite()) continue;
    const Eigen::Vector3f& p = c.points[i];
    if (p.z() > 1.9f) {
      ASSERT_LT(angle_deg(r.normals[i], -Eigen::Vector3f::UnitZ()), 0.5) << i;
    } else {
      const Eigen::Vector3f truth = Eigen::Vector3f(p.x(), 0, p.z() - 1.2f).normalized();
      cyl_err += angle_deg(r.normals[i], truth);
      ++cyl;
    }
  }
  EXPECT_EQ(r.non_finite, holes);
  ASSERT_GT(cyl, 500u);
  EXPECT_LT(cyl_err / static_cast<double>(cyl), 3.0);
}

TEST(IntegralNormals, RejectsUnorganizedAndBadOptions) {
  PointCloud c;
  c.points.assign(10, Eigen::Vector3f(0, 0, 1));
  c.set_unorganized();
  EXPECT_THROW(estimate_integral_normals(c), InvalidArgument);
  const PointCloud o = render([](const Eigen::Vector3f&, auto, auto) { return 1.0f; });
  EXPECT_THROW(estimate_integral_normals(o, {.smoothing_size = 0}), InvalidArgument);
  EXPECT_THROW(estimate_integral_normals(o, {.max_depth_change_factor = -1}), InvalidArgument);
  EXPECT_THROW(estimate_integral_normals(o, {.smoothing_size = 3, .min_smoothing_size = 4}),
               InvalidArgument);
  const NormalsResult r =
      estimate_integral_normals(o, {.smoothing_size = 3, .depth_dependent_smoothing = true});
  EXPECT_LT(r.invalid, o.size() / 10);
}

}  // namespace
}  // namespace cloudforge
