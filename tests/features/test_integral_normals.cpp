#include "cloudforge/features/integral_normals.hpp"

#include <cmath>
#include <cstring>
#include <functional>
#include <random>
#include <vector>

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
  // Windows move off the step rather than shrink: a minimum window size costs nothing here.
  const NormalsResult wide =
      estimate_integral_normals(c, {.smoothing_size = 8, .min_smoothing_size = 4});
  EXPECT_TRUE(wide.normals[60 * kW + kW / 2 - 2].allFinite());
  EXPECT_EQ(wide.invalid, estimate_integral_normals(c, {.smoothing_size = 8}).invalid);
  // Without edge detection the windows straddle the step and tilt (the test can fail).
  const NormalsResult smear =
      estimate_integral_normals(c, {.smoothing_size = 8, .max_depth_change_factor = 10});
  EXPECT_GT(angle_deg(smear.normals[60 * kW + kW / 2 - 4], -Eigen::Vector3f::UnitZ()), 5.0);
}

// Gaussian depth noise of `sigma` metres on every pixel (fixed seed).
std::vector<float> depth_noise(float sigma, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0, sigma);
  std::vector<float> noise(kW * kH);
  for (auto& v : noise) v = g(rng);
  return noise;
}

TEST(IntegralNormals, NoisyStepKeepsFullWindowsOnEachSide) {
  // Two tilted planes, the right one 0.4 m behind the left: a vertical depth step at u = 80, with
  // depth noise (1.5 mm at ~1 m, a fifth of the pixel spacing). Pixels next to the step must get
  // normals as good as those far from it, from full windows on their own side: windows shrunk to
  // a few pixels are noise, windows across the step tilt.
  const Eigen::Vector3f nl = Eigen::Vector3f(0.2f, -0.1f, -1).normalized();
  const Eigen::Vector3f nr = Eigen::Vector3f(-0.3f, 0.2f, -1).normalized();
  const std::vector<float> noise = depth_noise(0.0015f, 11);
  const PointCloud c = render([&](const Eigen::Vector3f& ray, std::uint32_t u, std::uint32_t v) {
    const float z = u < kW / 2 ? plane_depth(ray, nl, -1.0f * std::abs(nl.z()))
                               : plane_depth(ray, nr, -1.4f * std::abs(nr.z()));
    return z + noise[v * kW + u];
  });
  const long half = 5;
  for (const auto m : kMethods) {
    const NormalsResult r = estimate_integral_normals(c, {.method = m, .smoothing_size = half});
    double near_sum = 0, far_sum = 0, near_max = 0;
    std::size_t near = 0, far = 0;
    for (std::uint32_t v = 10; v + 10 < kH; ++v) {
      for (std::uint32_t u = 10; u + 10 < kW; ++u) {
        const long from_step = u < kW / 2 ? long{kW / 2} - 1 - long{u} : long{u} - long{kW / 2};
        if (from_step == 0) continue;  // the step's own pixels: NaN
        const Eigen::Vector3f& nv = r.normals[v * kW + u];
        ASSERT_TRUE(nv.allFinite()) << static_cast<int>(m) << " u " << u << " v " << v;
        const double e = angle_deg(nv, u < kW / 2 ? nl : nr);
        if (from_step <= half) {
          near_sum += e;
          near_max = std::max(near_max, e);
          ++near;
        } else {
          far_sum += e;
          ++far;
        }
      }
    }
    const double near_mean = near_sum / static_cast<double>(near);
    const double far_mean = far_sum / static_cast<double>(far);
    EXPECT_LT(near_mean, 1.5 * far_mean + 0.5) << static_cast<int>(m);
    EXPECT_LT(near_max, 6.0) << static_cast<int>(m);
  }
}

TEST(IntegralNormals, DepthNoiseIsNotAnEdge) {
  // A plane at z ~ 2 with depth noise large enough that ~1% of neighbour pairs differ by more than
  // 2% of the depth: lone jumps that no disjoint pair repeats, so no edges, no NaN holes and no
  // shrunken (noisy) windows around them.
  const std::vector<float> noise = depth_noise(0.011f, 12);
  const PointCloud c = render([&](const Eigen::Vector3f&, std::uint32_t u, std::uint32_t v) {
    return 2.0f + noise[v * kW + u];
  });
  const NormalsResult r = estimate_integral_normals(c, {.smoothing_size = 8});
  EXPECT_LT(r.invalid, c.size() / 500);
  double sum = 0;
  std::size_t good = 0;
  for (const Eigen::Vector3f& nv : r.normals) {
    if (!nv.allFinite()) continue;
    sum += angle_deg(nv, -Eigen::Vector3f::UnitZ());
    ++good;
  }
  EXPECT_LT(sum / static_cast<double>(good), 3.0);
}

TEST(IntegralNormals, MinimumWindowOnAThinStrip) {
  // A strip 6 pixels wide at z = 1 in front of a wall at z = 2: its outer columns are edge pixels,
  // so no window wider than 3 fits on it; with min_smoothing_size 2 it is NaN rather than noisy.
  const PointCloud c = render([](const Eigen::Vector3f&, std::uint32_t u, std::uint32_t) {
    return u >= 77 && u < 83 ? 1.0f : 2.0f;
  });
  const NormalsResult any = estimate_integral_normals(c, {.smoothing_size = 8});
  const NormalsResult min2 =
      estimate_integral_normals(c, {.smoothing_size = 8, .min_smoothing_size = 2});
  for (std::uint32_t u = 78; u < 82; ++u) {
    EXPECT_TRUE(any.normals[60 * kW + u].allFinite()) << u;
    EXPECT_FALSE(min2.normals[60 * kW + u].allFinite()) << u;
  }
  EXPECT_TRUE(min2.normals[60 * kW + 75].allFinite());  // the wall, next to the strip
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
