// RGB-D odometry on the three PCL grabber frames in $CLOUDFORGE_DATA/rgbd (a hand-held Kinect,
// 0.25 s apart), against Open3D 0.16's answer on the same frames.
#include <gtest/gtest.h>

#include <array>
#include <numbers>
#include <string>

#include "cloudforge/io/image/image_io.hpp"
#include "cloudforge/rgbd/intrinsics.hpp"
#include "cloudforge/rgbd/odometry.hpp"
#include "rgbd/rgbd_scene.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

namespace {

// Open3D 0.16.1 compute_rgbd_odometry(source, target, intrinsic 525/525/320/240, identity,
// RGBDOdometryJacobianFromHybridTerm(), OdometryOption() with depth_max = 4), the frames as
// RGBDImage.create_from_color_and_depth(depth_scale=1000, depth_trunc=4,
// convert_rgb_to_intensity=True) of PNG copies (bench/peers/open3d_odometry.py): 3 x 4 rows.
constexpr std::array<double, 12> kOpen3d1to0 = {
    0.999864859,  -0.010744572, 0.012442581,  -0.001903667, 0.010780080, 0.999938000,
    -0.002790201, 0.005147391,  -0.012411830, 0.002923956,  0.999918695, -0.002740616};
constexpr std::array<double, 12> kOpen3d2to1 = {
    0.999989995, -0.003564363, 0.002702976,  0.002969892,  0.003539791, 0.999952858,
    0.009041640, 0.005312749,  -0.002735077, -0.009031981, 0.999955470, -0.002722392};

Eigen::Isometry3d pose_of(const std::array<double, 12>& m) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) t.matrix()(r, c) = m[std::size_t(r * 4 + c)];
  }
  return t;
}

}  // namespace

TEST(RgbdOdometryGrabberFrames, ConsecutiveFramesMatchOpen3d) {
  CLOUDFORGE_REQUIRE_DATA(calibration_path, "rgbd/intrinsics.xml");
  const RgbdCalibration calibration =
      read_rgbd_calibration(calibration_path, {.width = 640, .height = 480});
  std::vector<RgbdFrame> frames;
  for (const char* stamp :
       {"20121214T142255.814212", "20121214T142256.068683", "20121214T142256.332395"}) {
    const std::string base = "rgbd/frame_" + std::string(stamp);
    CLOUDFORGE_REQUIRE_DATA(depth_path, base + "_depth.tiff");
    CLOUDFORGE_REQUIRE_DATA(rgb_path, base + "_rgb.tiff");
    const Image depth = read_image(depth_path), rgb = read_image(rgb_path);
    frames.push_back(make_rgbd_frame(depth, &rgb, calibration.depth,
                                     {.depth_scale = calibration.depth_scale, .max_depth = 4}));
  }
  const Eigen::Isometry3d open3d[2] = {pose_of(kOpen3d1to0), pose_of(kOpen3d2to1)};
  for (std::size_t i = 0; i < 2; ++i) {
    // On Kinect noise the intensity term still moves by ~0.1 mm per step after the default
    // iterations (converged false); tracked is the verdict that matters.
    const OdometryResult hybrid =
        estimate_rgbd_odometry(frames[i + 1], frames[i], {.photometric_weight = 0.05});
    ASSERT_TRUE(hybrid.tracked()) << hybrid.reason;
    EXPECT_GT(hybrid.fitness, 0.45);  // the rest: beyond 7 cm, normals apart or on edges
    EXPECT_LT(hybrid.rmse, 0.01);
    // A small motion: under 2 cm and 2 degrees between the frames.
    EXPECT_LT(hybrid.transform.translation().norm(), 0.02);
    EXPECT_LT(test::rotation_error_deg(hybrid.transform, Eigen::Isometry3d::Identity()), 2.0);
    // Ours and Open3D's hybrid agree to 0.6 mm / 0.05 deg (1 -> 0) and 1.4 mm / 0.11 deg
    // (2 -> 1); two different solvers on Kinect noise, so the bound is 2.5 mm and 0.25 deg.
    EXPECT_LT(test::translation_error(hybrid.transform, open3d[i]), 2.5e-3) << i;
    EXPECT_LT(test::rotation_error_deg(hybrid.transform, open3d[i]), 0.25) << i;
    // Geometry alone tracks too, farther from the hybrid answer (4.6 mm on 1 -> 0).
    const OdometryResult geometric = estimate_rgbd_odometry(frames[i + 1], frames[i]);
    ASSERT_TRUE(geometric.tracked()) << geometric.reason;
    EXPECT_TRUE(geometric.converged);
    EXPECT_LT(test::translation_error(geometric.transform, open3d[i]), 6e-3) << i;
    EXPECT_LT(test::rotation_error_deg(geometric.transform, open3d[i]), 0.5) << i;
  }
}
