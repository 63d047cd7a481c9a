// RGB-D odometry's inputs: frames, the pyramid (intrinsics, depth averaging, normals) and the
// errors for bad arguments.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "cloudforge/core/error.hpp"
#include "cloudforge/rgbd/odometry.hpp"
#include "rgbd/rgbd_scene.hpp"

using namespace cloudforge;
using namespace cloudforge::test;

namespace {

// A frame of the plane z = z0 + slope * x (camera frame), no intensity.
RgbdFrame sloped_plane(double z0, double slope, const PinholeIntrinsics& k) {
  RgbdFrame f;
  f.intrinsics = k;
  for (std::uint32_t v = 0; v < k.height; ++v) {
    for (std::uint32_t u = 0; u < k.width; ++u) {
      // z = z0 + slope * (u - cx) z / fx  =>  z = z0 / (1 - slope (u - cx) / fx)
      f.depth.push_back(float(z0 / (1 - slope * (u - k.cx) / k.fx)));
    }
  }
  return f;
}

std::string option_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.option();
  }
  return "(nothing thrown)";
}

}  // namespace

TEST(RgbdPyramid, HalvesIntrinsicsAboutPixelCentres) {
  const RgbdPyramid p = make_rgbd_pyramid(sloped_plane(2, 0.5, kinect_intrinsics()));
  ASSERT_EQ(p.levels.size(), 3u);
  const PinholeIntrinsics& k2 = p.levels[2].intrinsics;
  EXPECT_EQ(k2.width, 160u);
  EXPECT_EQ(k2.height, 120u);
  EXPECT_DOUBLE_EQ(k2.fx, 525.0 / 4);
  EXPECT_DOUBLE_EQ(k2.cx, ((320 - 0.5) / 2 - 0.5) / 2);
  // Coarse points stay on the plane z = 2 + 0.5 x and its normals are the plane's.
  const Eigen::Vector3f truth = Eigen::Vector3f(0.5f, 0, -1).normalized();
  for (const RgbdPyramidLevel& level : p.levels) {
    double worst = 0, worst_normal = 0;
    std::size_t normals = 0;
    for (std::size_t i = 0; i < level.points.size(); ++i) {
      const Eigen::Vector3f& q = level.points[i];
      ASSERT_TRUE(q.allFinite());
      worst = std::max(worst, std::abs(double(q.z()) - (2 + 0.5 * q.x())));
      if (!level.normals[i].allFinite()) continue;
      ++normals;
      worst_normal = std::max(worst_normal, double((level.normals[i] - truth).norm()));
    }
    EXPECT_LT(worst, 2e-3);  // averaging depths across a 2 x 2 block bends a slope slightly
    EXPECT_LT(worst_normal, 1e-3);
    // Only the one-pixel border has no normal.
    const std::size_t w = level.intrinsics.width, h = level.intrinsics.height;
    EXPECT_EQ(normals, (w - 2) * (h - 2));
  }
}

TEST(RgbdPyramid, KeepsForegroundAndBackgroundApartAndMarksJumps) {
  const PinholeIntrinsics k = kinect_intrinsics(64, 48);
  RgbdFrame f;
  f.intrinsics = k;
  // Left half at 1 m, right half at 2 m, the edge inside a 2 x 2 block (u = 32.. is far).
  for (std::uint32_t v = 0; v < k.height; ++v) {
    for (std::uint32_t u = 0; u < k.width; ++u) f.depth.push_back(u < 33 ? 1.0f : 2.0f);
  }
  f.depth[10 * 64 + 10] = std::numeric_limits<float>::quiet_NaN();
  const RgbdPyramid p = make_rgbd_pyramid(f, {.levels = 2});
  const RgbdPyramidLevel& coarse = p.levels[1];
  for (const Eigen::Vector3f& q : coarse.points) {
    EXPECT_TRUE(std::abs(q.z() - 1) < 1e-6 || std::abs(q.z() - 2) < 1e-6) << q.z();
  }
  // The block (5, 5) holding the invalid pixel averages the other three.
  EXPECT_FLOAT_EQ(coarse.points[5 * 32 + 5].z(), 1.0f);
  const RgbdPyramidLevel& fine = p.levels[0];
  EXPECT_FALSE(fine.normals[20 * 64 + 32].allFinite());  // beside the jump
  EXPECT_FALSE(fine.normals[20 * 64 + 33].allFinite());
  EXPECT_FALSE(fine.normals[10 * 64 + 11].allFinite());  // beside the invalid pixel
  EXPECT_TRUE(fine.normals[20 * 64 + 20].allFinite());
  EXPECT_NEAR(fine.normals[20 * 64 + 20].z(), -1.0f, 1e-6);  // facing the camera
}

TEST(RgbdPyramid, IntensityGradientIsPerPixel) {
  const PinholeIntrinsics k = kinect_intrinsics(32, 24);
  RgbdFrame f = sloped_plane(1, 0, k);
  for (std::uint32_t v = 0; v < k.height; ++v) {
    for (std::uint32_t u = 0; u < k.width; ++u)
      f.intensity.push_back(0.01f * float(u) + 0.02f * float(v));
  }
  const RgbdPyramid p = make_rgbd_pyramid(f, {.levels = 2});
  EXPECT_NEAR(p.levels[0].gradient_u[5 * 32 + 5], 0.01f, 1e-6);
  EXPECT_NEAR(p.levels[0].gradient_v[5 * 32 + 5], 0.02f, 1e-6);
  EXPECT_NEAR(p.levels[1].gradient_u[5 * 16 + 5], 0.02f, 1e-6);  // twice per coarse pixel
  EXPECT_NEAR(p.levels[1].intensity[0], 0.01f * 0.5f + 0.02f * 0.5f, 1e-6);
}

TEST(RgbdOdometryInput, BadArgumentsAreNamed) {
  const PinholeIntrinsics k = kinect_intrinsics(64, 48);
  const RenderedFrame r = render(box_room(), k, Eigen::Isometry3d::Identity());
  const RgbdFrame frame = make_rgbd_frame(r.depth, &r.colour, k);
  EXPECT_EQ(frame.depth.size(), 64u * 48u);
  const Image small = Image::make(32, 24, 1, PixelType::UInt16);
  EXPECT_EQ(option_of([&] { (void)make_rgbd_frame(r.depth, &small, k); }), "colour");
  EXPECT_EQ(option_of([&] { (void)make_rgbd_frame(small, nullptr, k); }), "intrinsics");
  PinholeIntrinsics bad = k;
  bad.fx = 0;
  EXPECT_EQ(option_of([&] { (void)make_rgbd_frame(r.depth, nullptr, bad); }), "intrinsics");
  const Image rgb = Image::make(64, 48, 3, PixelType::UInt8);
  EXPECT_EQ(option_of([&] { (void)make_rgbd_frame(rgb, nullptr, k); }), "depth");
  EXPECT_EQ(option_of([&] { (void)make_rgbd_frame(r.depth, nullptr, k, {.max_depth = -1}); }),
            "max_depth");
  RgbdFrame truncated = frame;
  truncated.depth.pop_back();
  EXPECT_EQ(option_of([&] { (void)estimate_rgbd_odometry(truncated, frame); }), "source");
  EXPECT_EQ(option_of([&] { (void)estimate_rgbd_odometry(frame, truncated); }), "target");
  RgbdFrame grey_less = frame;
  grey_less.intensity.clear();
  EXPECT_EQ(option_of([&] {
              (void)estimate_rgbd_odometry(frame, grey_less, {.photometric_weight = 0.1});
            }),
            "target");
  EXPECT_EQ(option_of([&] { (void)estimate_rgbd_odometry(frame, frame, {.iterations = {}}); }),
            "iterations");
  EXPECT_EQ(option_of([&] { (void)estimate_rgbd_odometry(frame, frame, {.max_distance = 0}); }),
            "max_distance");
  EXPECT_EQ(
      option_of([&] { (void)estimate_rgbd_odometry(frame, frame, {.max_normal_angle_deg = 200}); }),
      "max_normal_angle_deg");
  Eigen::Isometry3d sheared = Eigen::Isometry3d::Identity();
  sheared.matrix()(0, 1) = 0.5;
  EXPECT_EQ(option_of([&] { (void)estimate_rgbd_odometry(frame, frame, {.initial = sheared}); }),
            "initial");
  const RgbdPyramid one_level = make_rgbd_pyramid(frame, {.levels = 1});
  EXPECT_EQ(option_of([&] { (void)estimate_rgbd_odometry(one_level, one_level); }), "source");
}
