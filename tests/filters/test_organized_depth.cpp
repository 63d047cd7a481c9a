// Organized depth filters on synthetic depth images rendered with known intrinsics: a wall with a
// box in front of it (a step edge), a cylinder and a slanted plane, with noise and holes.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numeric>
#include <optional>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "cloudforge/core/camera.hpp"
#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/filters/organized_depth.hpp"

using namespace cloudforge;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

PinholeIntrinsics camera(std::uint32_t w, std::uint32_t h) {
  PinholeIntrinsics k;
  k.width = w;
  k.height = h;
  k.fx = 300;
  k.fy = 310;
  k.cx = 0.5 * (w - 1) + 3.25;
  k.cy = 0.5 * (h - 1) - 2.5;
  return k;
}

// Depth along the ray of pixel (u, v); nullopt where nothing is hit.
using Scene = std::function<std::optional<double>(const PinholeIntrinsics&, double u, double v)>;

// A wall at 2 m; a box face at 1.5 m over a pixel rectangle (the step edge).
std::optional<double> wall_and_box(const PinholeIntrinsics& k, double u, double v) {
  const double x0 = 0.3 * k.width, x1 = 0.6 * k.width, y0 = 0.25 * k.height, y1 = 0.7 * k.height;
  return (u >= x0 && u < x1 && v >= y0 && v < y1) ? 1.5 : 2.0;
}

// wall_and_box plus a vertical cylinder (axis along y through x = -0.35, z = 1.7, radius 0.15).
std::optional<double> with_cylinder(const PinholeIntrinsics& k, double u, double v) {
  double z = *wall_and_box(k, u, v);
  const double a = (u - k.cx) / k.fx;  // ray (a, b, 1)
  const double x0 = -0.35, z0 = 1.7, r = 0.15;
  // (t a - x0)^2 + (t - z0)^2 = r^2
  const double qa = a * a + 1, qb = -2 * (a * x0 + z0), qc = x0 * x0 + z0 * z0 - r * r;
  const double disc = qb * qb - 4 * qa * qc;
  if (disc >= 0) z = std::min(z, (-qb - std::sqrt(disc)) / (2 * qa));
  return z;
}

// The plane z = 1.4 + 0.12 x + 0.08 y.
constexpr double kPa = 0.12, kPb = 0.08, kPc = 1.4;
std::optional<double> slanted_plane(const PinholeIntrinsics& k, double u, double v) {
  const double a = (u - k.cx) / k.fx, b = (v - k.cy) / k.fy;
  return kPc / (1 - kPa * a - kPb * b);  // t = c + pa t a + pb t b
}
double distance_to_plane(const Eigen::Vector3f& p) {
  return std::abs(double(p.z()) - kPa * p.x() - kPb * p.y() - kPc) /
         std::sqrt(1 + kPa * kPa + kPb * kPb);
}

// An organized cloud of `scene` with colours and an extra field that identify each pixel.
PointCloud render(const PinholeIntrinsics& k, const Scene& scene) {
  PointCloud c;
  c.width = k.width;
  c.height = k.height;
  c.points.resize(std::size_t(k.width) * k.height);
  c.colors.resize(c.points.size());
  c.intensity.resize(c.points.size());
  Attribute& label = c.extra.add("label", ScalarType::UInt32, 1, c.points.size());
  for (std::uint32_t v = 0; v < k.height; ++v) {
    for (std::uint32_t u = 0; u < k.width; ++u) {
      const std::size_t i = std::size_t(v) * k.width + u;
      const auto z = scene(k, u, v);
      c.points[i] = z ? Eigen::Vector3f(k.unproject(u, v, *z).cast<float>())
                      : Eigen::Vector3f::Constant(kNaN);
      c.colors[i] = {std::uint8_t(u), std::uint8_t(v), std::uint8_t(u ^ v)};
      c.intensity[i] = float(i);
      label.set(i, 0, double(i));
    }
  }
  return c;
}

// Moves pixel i to depth z along its ray.
void set_depth(PointCloud& c, std::size_t i, double z) {
  c.points[i] = (c.points[i].cast<double>() * (z / c.points[i].z())).cast<float>();
}

void punch_disk(PointCloud& c, double cu, double cv, double radius) {
  for (std::uint32_t v = 0; v < c.height; ++v) {
    for (std::uint32_t u = 0; u < c.width; ++u) {
      if ((u - cu) * (u - cu) + (v - cv) * (v - cv) <= radius * radius) {
        c.points[std::size_t(v) * c.width + u] = Eigen::Vector3f::Constant(kNaN);
      }
    }
  }
}

// Pixels within `margin` pixels of the image border or of a depth change of more than `jump`
// metres in the clean image: where a window straddles an edge or is clipped.
std::vector<bool> near_edges(const PointCloud& clean, int margin, float jump = 0.1f) {
  const int w = int(clean.width), h = int(clean.height);
  std::vector<bool> near(clean.size(), false);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const float z = clean.points[std::size_t(v * w + u)].z();
      for (int dv = -margin; dv <= margin; ++dv) {
        for (int du = -margin; du <= margin; ++du) {
          const int x = u + du, y = v + dv;
          if (x < 0 || y < 0 || x >= w || y >= h ||
              std::abs(clean.points[std::size_t(y * w + x)].z() - z) > jump) {
            near[std::size_t(v * w + u)] = true;
          }
        }
      }
    }
  }
  return near;
}

}  // namespace

TEST(OrganizedDepthMedian, RemovesSaltNoise) {
  const PinholeIntrinsics k = camera(160, 120);
  const PointCloud clean = render(k, with_cylinder);
  PointCloud noisy = clean;
  std::vector<std::size_t> salted(noisy.size());
  std::iota(salted.begin(), salted.end(), 0);
  std::shuffle(salted.begin(), salted.end(), std::mt19937(3));
  salted.resize(400);  // 2% of the pixels, distinct
  for (std::size_t s = 0; s < salted.size(); ++s) {
    set_depth(noisy, salted[s], noisy.points[salted[s]].z() + (s % 2 ? 0.3 : -0.3));
  }
  const PointCloud out = median_filter_depth(noisy, {.window = 5});
  // Away from edges, the border and the cylinder's grazing sides, every pixel, salted or not,
  // ends within the clean depths of its window (a salted neighbour can shift the median by one
  // rank on a sloped surface), and exactly on them where the window is flat.
  const std::vector<bool> edge = near_edges(clean, 2, 0.03f);
  const int w = int(clean.width);
  std::size_t restored = 0, exact = 0;
  for (std::size_t i = 0; i < clean.size(); ++i) {
    if (edge[i]) continue;
    float lo = INFINITY, hi = -INFINITY;
    for (int dv = -2; dv <= 2; ++dv) {
      for (int du = -2; du <= 2; ++du) {
        const float z = clean.points[std::size_t(int(i) + dv * w + du)].z();
        lo = std::min(lo, z), hi = std::max(hi, z);
      }
    }
    const float z = out.points[i].z();
    ASSERT_GE(z, lo - 1e-6f) << i;
    ASSERT_LE(z, hi + 1e-6f) << i;
    if (std::find(salted.begin(), salted.end(), i) == salted.end()) continue;
    EXPECT_GT(std::abs(noisy.points[i].z() - clean.points[i].z()), 0.29f);
    ++restored;
    if (hi == lo) {
      EXPECT_LT((out.points[i] - clean.points[i]).norm(), 1e-6f) << i;
      ++exact;
    }
  }
  EXPECT_GT(restored, 250u);
  EXPECT_GT(exact, 150u);
}

TEST(OrganizedDepthMedian, MaxDepthChangeKeepsTheStepEdge) {
  const PinholeIntrinsics k = camera(120, 90);
  const PointCloud clean = render(k, wall_and_box);
  // Without a limit the box's corners are voted away by the wall around them.
  const PointCloud smeared = median_filter_depth(clean, {.window = 7});
  std::size_t moved = 0;
  for (std::size_t i = 0; i < clean.size(); ++i) {
    moved += std::abs(smeared.points[i].z() - clean.points[i].z()) > 0.4f ? 1 : 0;
  }
  EXPECT_GT(moved, 0u);
  // With it, every pixel keeps its side of the edge (depth constant on each side: exactly).
  const PointCloud kept = median_filter_depth(clean, {.window = 7, .max_depth_change = 0.1});
  for (std::size_t i = 0; i < clean.size(); ++i) {
    ASSERT_EQ(kept.points[i], clean.points[i]) << i;
  }
}

TEST(OrganizedDepthMedian, KeepsRaysLayoutAndAttributes) {
  const PinholeIntrinsics k = camera(80, 60);
  PointCloud cloud = render(k, with_cylinder);
  std::mt19937 rng(8);
  std::normal_distribution<double> noise(0, 0.01);
  for (std::size_t i = 0; i < cloud.size(); ++i)
    set_depth(cloud, i, cloud.points[i].z() + noise(rng));
  for (std::size_t i = 0; i < cloud.size(); i += 17)
    cloud.points[i] = Eigen::Vector3f::Constant(kNaN);
  for (const PointCloud& out :
       {median_filter_depth(cloud, {.window = 3}), bilateral_filter_depth(cloud, {})}) {
    EXPECT_EQ(out.width, cloud.width);
    EXPECT_EQ(out.height, cloud.height);
    EXPECT_EQ(out.colors, cloud.colors);
    EXPECT_EQ(out.intensity, cloud.intensity);
    EXPECT_EQ(out.extra, cloud.extra);
    std::size_t changed = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      ASSERT_EQ(is_finite(out.points[i]), is_finite(cloud.points[i])) << i;
      if (!is_finite(cloud.points[i])) continue;
      // Still on the pixel's ray: x/z and y/z unchanged.
      EXPECT_NEAR(out.points[i].x() / out.points[i].z(), cloud.points[i].x() / cloud.points[i].z(),
                  1e-6);
      EXPECT_NEAR(out.points[i].y() / out.points[i].z(), cloud.points[i].y() / cloud.points[i].z(),
                  1e-6);
      changed += out.points[i] != cloud.points[i] ? 1 : 0;
    }
    EXPECT_GT(changed, cloud.size() / 2);
  }
}

TEST(OrganizedDepthBilateral, SmoothsNoiseWithoutSmearingTheEdge) {
  const PinholeIntrinsics k = camera(160, 120);
  const PointCloud clean = render(k, wall_and_box);
  PointCloud noisy = clean;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 0.003);
  for (std::size_t i = 0; i < noisy.size(); ++i)
    set_depth(noisy, i, noisy.points[i].z() + noise(rng));
  const std::vector<bool> edge = near_edges(clean, 1);
  const auto rms = [&](const PointCloud& c, bool at_edge) {
    double s = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (edge[i] != at_edge) continue;
      s += std::pow(c.points[i].z() - clean.points[i].z(), 2);
      ++n;
    }
    return std::sqrt(s / double(n));
  };
  const PointCloud out = bilateral_filter_depth(noisy, {.sigma_spatial = 2, .sigma_depth = 0.01});
  EXPECT_LT(rms(out, false), rms(noisy, false) / 3);
  EXPECT_LT(rms(out, true), 0.003);  // beside the edge: still on its own side
  // Without the depth term the edge smears by centimetres.
  const PointCloud blurred =
      bilateral_filter_depth(noisy, {.sigma_spatial = 2, .sigma_depth = 100});
  EXPECT_GT(rms(blurred, true), 0.05);
}

TEST(OrganizedDepthFill, FilledHolesLieOnThePlane) {
  const PinholeIntrinsics k = camera(160, 120);
  const PointCloud clean = render(k, slanted_plane);
  PointCloud holed = clean;
  punch_disk(holed, 30, 30, 4);
  punch_disk(holed, 100, 70, 3.5);
  punch_disk(holed, 140, 20, 2);
  for (std::uint32_t u = 40; u < 90; ++u)
    holed.points[100 * 160 + u] = Eigen::Vector3f::Constant(kNaN);
  holed.points[5 * 160 + 80] = Eigen::Vector3f::Constant(kNaN);
  const std::size_t missing = holed.size() - count_finite(holed);

  const auto worst_error = [&](const FillDepthHolesResult& r) {
    EXPECT_EQ(r.filled, missing);
    EXPECT_EQ(r.holes, 5u);
    EXPECT_EQ(count_finite(r.cloud), r.cloud.size());
    double worst = 0;
    for (std::size_t i = 0; i < holed.size(); ++i) {
      if (is_finite(holed.points[i])) {
        EXPECT_EQ(r.cloud.points[i], holed.points[i]);
        continue;
      }
      worst = std::max(worst, distance_to_plane(r.cloud.points[i]));
      // On its own pixel's ray (true intrinsics, even when they were estimated).
      const Eigen::Vector2d px = k.project(r.cloud.points[i].cast<double>());
      EXPECT_NEAR(px.x(), double(i % 160), 1e-3);
      EXPECT_NEAR(px.y(), double(i / 160), 1e-3);
    }
    return worst;
  };
  for (const bool given : {true, false}) {
    FillDepthHolesOptions opt{.extrapolate = true};
    if (given) opt.intrinsics = k;
    EXPECT_LT(worst_error(fill_depth_holes(holed, opt)), 1e-4) << "given " << given;
    // The plain mean lags on this slant (about 0.6 mm of depth per pixel) towards the middle of
    // the 9-pixel-wide disk.
    opt.extrapolate = false;
    const double lag = worst_error(fill_depth_holes(holed, opt));
    EXPECT_GT(lag, 1e-3) << "given " << given;
    EXPECT_LT(lag, 5e-3) << "given " << given;
  }
}

TEST(OrganizedDepthFill, ExactOnConstantDepth) {
  const PinholeIntrinsics k = camera(120, 90);
  PointCloud holed = render(k, [](const PinholeIntrinsics&, double, double) { return 1.25; });
  punch_disk(holed, 60, 45, 15);
  const FillDepthHolesResult r = fill_depth_holes(holed);  // estimated intrinsics
  EXPECT_GT(r.filled, 600u);
  for (std::size_t i = 0; i < holed.size(); ++i) {
    ASSERT_NEAR(r.cloud.points[i].z(), 1.25f, 1e-6f) << i;
    const Eigen::Vector2d px = k.project(r.cloud.points[i].cast<double>());
    ASSERT_NEAR(px.x(), double(i % 120), 1e-3);
    ASSERT_NEAR(px.y(), double(i / 120), 1e-3);
  }
}

TEST(OrganizedDepthFill, FillsInOrderOfValidNeighbourCount) {
  // 5 x 5, border valid, the 3 x 3 inside missing. Pixel numbers:
  //   0  1  2  3  4
  //   5 [6  7  8] 9
  //  10 [11 12 13] 14
  //  15 [16 17 18] 19
  //  20 21 22 23 24
  // Inner corners start with 2 valid neighbours, edge middles with 1, the centre with 0. Ties go
  // to the lower index, and every fill raises its neighbours' counts.
  PinholeIntrinsics k;
  k.width = k.height = 5;
  k.fx = k.fy = 10;
  k.cx = k.cy = 2;
  PointCloud c = render(k, [](const PinholeIntrinsics&, double, double) { return 1.0; });
  for (std::size_t i : {6, 7, 8, 11, 12, 13, 16, 17, 18})
    c.points[i] = Eigen::Vector3f::Constant(kNaN);
  const FillDepthHolesResult r = fill_depth_holes(c, {.intrinsics = k});
  // 6 (2) -> 7, 11 rise to 2; 7 (2, lowest) -> 8 to 3, 12 to 1; 8 (3) -> 13 to 2; 11 (2) -> 12 to
  // 2, 16 to 3; 16 (3) -> 17 to 2; 12 (2) -> 13 and 17 to 3; 13 (3) -> 18 to 3; 17 (3) -> 18 to 4.
  EXPECT_EQ(r.fill_order, (std::vector<std::size_t>{6, 7, 8, 11, 16, 12, 13, 17, 18}));
  for (std::size_t i = 0; i < c.size(); ++i) EXPECT_NEAR(r.cloud.points[i].z(), 1.0f, 1e-6f);
}

TEST(OrganizedDepthFill, MeanDepthAndAttributesFromTheNearestNeighbour) {
  PinholeIntrinsics k;
  k.width = k.height = 3;
  k.fx = k.fy = 10;
  k.cx = k.cy = 1;
  PointCloud c = render(k, [](const PinholeIntrinsics&, double u, double v) {
    return 1.0 + u + 3 * v;  // up (1) = 2, left (3) = 4, right (5) = 6, down (7) = 8
  });
  c.points[4] = Eigen::Vector3f::Constant(kNaN);
  const FillDepthHolesResult r = fill_depth_holes(c, {.intrinsics = k});
  ASSERT_EQ(r.filled, 1u);
  EXPECT_DOUBLE_EQ(r.cloud.points[4].z(), 5.0);  // (2 + 4 + 6 + 8) / 4
  EXPECT_EQ(r.cloud.points[4].x(), 0.0f);        // the principal point's ray
  // Left (4) and right (6) are both 1 from 5: the lower index, left, gives its attributes.
  EXPECT_EQ(r.cloud.colors[4], c.colors[3]);
  EXPECT_EQ(r.cloud.intensity[4], c.intensity[3]);
  EXPECT_EQ(r.cloud.extra.find("label")->get(4), 3.0);
}

TEST(OrganizedDepthFill, HonoursMaxHoleSizeAndMaxIterations) {
  const PinholeIntrinsics k = camera(20, 20);
  PointCloud c = render(k, wall_and_box);
  for (std::uint32_t v = 5; v < 10; ++v) {
    for (std::uint32_t u = 5; u < 10; ++u) c.points[v * 20 + u] = Eigen::Vector3f::Constant(kNaN);
  }
  c.points[15 * 20 + 15] = Eigen::Vector3f::Constant(kNaN);
  FillDepthHolesResult r = fill_depth_holes(c, {.intrinsics = k, .max_hole_size = 24});
  EXPECT_EQ(r.holes, 2u);
  EXPECT_EQ(r.holes_too_large, 1u);
  EXPECT_EQ(r.filled, 1u);
  r = fill_depth_holes(c, {.intrinsics = k, .max_iterations = 1});
  EXPECT_EQ(r.filled, 16u + 1u);  // the 5 x 5 hole's outer ring and the single pixel
  for (std::uint32_t v = 6; v < 9; ++v) {
    for (std::uint32_t u = 6; u < 9; ++u) EXPECT_FALSE(is_finite(r.cloud.points[v * 20 + u]));
  }
  r = fill_depth_holes(c, {.intrinsics = k, .max_iterations = 2});
  EXPECT_EQ(r.filled, 16u + 8u + 1u);
  EXPECT_FALSE(is_finite(r.cloud.points[7 * 20 + 7]));
  r = fill_depth_holes(c, {.intrinsics = k, .max_hole_size = 0});
  EXPECT_EQ(r.filled, 26u);
}

TEST(OrganizedDepthFill, LeavesPointsBehindTheSensorAlone) {
  const PinholeIntrinsics k = camera(8, 8);
  PointCloud c = render(k, wall_and_box);
  const Eigen::Vector3f behind(0.1f, 0.1f, -1.0f);  // finite, but no depth along a pixel ray
  c.points[3 * 8 + 3] = behind;
  c.points[3 * 8 + 4] = Eigen::Vector3f::Constant(kNaN);
  const FillDepthHolesResult r = fill_depth_holes(c, {.intrinsics = k});
  EXPECT_EQ(r.fill_order, std::vector<std::size_t>{3 * 8 + 4});
  EXPECT_EQ(r.cloud.points[3 * 8 + 3], behind);
  EXPECT_EQ(median_filter_depth(c).points[3 * 8 + 3], behind);
}

TEST(OrganizedDepthFill, EstimatesTheIntrinsics) {
  const PinholeIntrinsics k = camera(160, 120);
  const PinholeIntrinsics e = estimate_pinhole_intrinsics(render(k, with_cylinder));
  EXPECT_EQ(e.width, 160u);
  EXPECT_EQ(e.height, 120u);
  EXPECT_NEAR(e.fx, k.fx, 1e-3);
  EXPECT_NEAR(e.fy, k.fy, 1e-3);
  EXPECT_NEAR(e.cx, k.cx, 1e-3);
  EXPECT_NEAR(e.cy, k.cy, 1e-3);
  // A single valid point cannot give a fit.
  PointCloud one = render(k, with_cylinder);
  for (std::size_t i = 1; i < one.size(); ++i) one.points[i] = Eigen::Vector3f::Constant(kNaN);
  EXPECT_THROW(estimate_pinhole_intrinsics(one), InvalidArgument);
  EXPECT_THROW(fill_depth_holes(one, {.max_hole_size = 0}), InvalidArgument);
  EXPECT_EQ(fill_depth_holes(one).holes_too_large, 1u);  // nothing to fill, nothing to estimate
}

TEST(OrganizedDepthFilters, FollowTheSensorPose) {
  const PinholeIntrinsics k = camera(80, 60);
  PointCloud local = render(k, slanted_plane);
  std::mt19937 rng(2);
  std::normal_distribution<double> noise(0, 0.01);
  for (std::size_t i = 0; i < local.size(); ++i)
    set_depth(local, i, local.points[i].z() + noise(rng));
  punch_disk(local, 30, 30, 3);
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  pose.rotate(Eigen::AngleAxisf(0.7f, Eigen::Vector3f(1, 2, 3).normalized()));
  pose.pretranslate(Eigen::Vector3f(4, -2, 1));
  PointCloud world = local;
  for (auto& p : world.points) p = pose * p;
  world.sensor_pose = pose;
  const auto same = [&](const PointCloud& a, const PointCloud& b) {
    for (std::size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(is_finite(a.points[i]), is_finite(b.points[i])) << i;
      if (is_finite(a.points[i])) {
        EXPECT_LT((pose * a.points[i] - b.points[i]).norm(), 2e-5f) << i;
      }
    }
  };
  same(median_filter_depth(local, {.window = 5}), median_filter_depth(world, {.window = 5}));
  same(bilateral_filter_depth(local, {}), bilateral_filter_depth(world, {}));
  same(fill_depth_holes(local, {.intrinsics = k}).cloud,
       fill_depth_holes(world, {.intrinsics = k}).cloud);
  same(fill_depth_holes(local).cloud, fill_depth_holes(world).cloud);
}

TEST(OrganizedDepthFilters, IdenticalForAnyThreadCount) {
  const PinholeIntrinsics k = camera(320, 240);
  PointCloud cloud = render(k, with_cylinder);
  std::mt19937 rng(6);
  std::normal_distribution<double> noise(0, 0.004);
  for (std::size_t i = 0; i < cloud.size(); ++i)
    set_depth(cloud, i, cloud.points[i].z() + noise(rng));
  std::uniform_real_distribution<double> at(0, 1);
  for (int h = 0; h < 60; ++h) punch_disk(cloud, 320 * at(rng), 240 * at(rng), 1 + 5 * at(rng));
  const auto run = [&] {
    return std::vector<PointCloud>{
        median_filter_depth(cloud, {.window = 5, .max_depth_change = 0.05}),
        bilateral_filter_depth(cloud, {.sigma_spatial = 3}), fill_depth_holes(cloud).cloud};
  };
  set_thread_limit(1);
  const auto one = run();
  set_thread_limit(0);
  const auto all = run();
  for (std::size_t f = 0; f < one.size(); ++f) EXPECT_TRUE(one[f].identical_to(all[f])) << f;
  EXPECT_EQ(count_finite(all[2]), all[2].size());
}

TEST(OrganizedDepthFilters, RejectUnorganizedCloudsAndBadOptions) {
  PointCloud flat = render(camera(10, 10), wall_and_box);
  flat.set_unorganized();
  EXPECT_THROW(median_filter_depth(flat), InvalidArgument);
  EXPECT_THROW(bilateral_filter_depth(flat), InvalidArgument);
  EXPECT_THROW(fill_depth_holes(flat), InvalidArgument);
  EXPECT_THROW(estimate_pinhole_intrinsics(flat), InvalidArgument);
  const PointCloud image = render(camera(10, 10), wall_and_box);
  EXPECT_THROW(median_filter_depth(image, {.window = 4}), InvalidArgument);
  EXPECT_THROW(median_filter_depth(image, {.window = 0}), InvalidArgument);
  // Windows past kMaxDepthWindow (odd ones too) and the sigmas implying them: refused, not a
  // wrapped pixel offset or a window^2 allocation.
  EXPECT_THROW(median_filter_depth(image, {.window = SIZE_MAX}), InvalidArgument);
  EXPECT_THROW(median_filter_depth(image, {.window = kMaxDepthWindow + 2}), InvalidArgument);
  EXPECT_THROW(bilateral_filter_depth(image, {.window = SIZE_MAX}), InvalidArgument);
  EXPECT_THROW(bilateral_filter_depth(image, {.sigma_spatial = 1e300}), InvalidArgument);
  EXPECT_THROW(median_filter_depth(image, {.max_depth_change = -1}), InvalidArgument);
  EXPECT_THROW(bilateral_filter_depth(image, {.sigma_spatial = 0}), InvalidArgument);
  EXPECT_THROW(bilateral_filter_depth(image, {.sigma_depth = -1}), InvalidArgument);
  EXPECT_THROW(bilateral_filter_depth(image, {.window = 6}), InvalidArgument);
  EXPECT_THROW(fill_depth_holes(image, {.intrinsics = camera(11, 10)}), InvalidArgument);
  PinholeIntrinsics bad = camera(10, 10);
  bad.fx = 0;
  EXPECT_THROW(fill_depth_holes(image, {.intrinsics = bad}), InvalidArgument);
}
