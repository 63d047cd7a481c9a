// The three PCL grabber frames in $CLOUDFORGE_DATA/rgbd: depth TIFF + colour TIFF + intrinsics.xml
// must give the PCDs PCL built from them, bit for bit (x, y, z, rgb; NaN in the same places).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "cloudforge/io/image/image_io.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "cloudforge/rgbd/intrinsics.hpp"
#include "cloudforge/rgbd/rgbd_to_cloud.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

TEST(RgbdGrabberFrames, MatchThePcdsPclBuilt) {
  CLOUDFORGE_REQUIRE_DATA(calibration_path, "rgbd/intrinsics.xml");
  const RgbdCalibration calibration =
      read_rgbd_calibration(calibration_path, {.width = 640, .height = 480});
  for (const char* stamp :
       {"20121214T142255.814212", "20121214T142256.068683", "20121214T142256.332395"}) {
    SCOPED_TRACE(stamp);
    const std::string base = "rgbd/frame_" + std::string(stamp);
    CLOUDFORGE_REQUIRE_DATA(depth_path, base + "_depth.tiff");
    CLOUDFORGE_REQUIRE_DATA(rgb_path, base + "_rgb.tiff");
    CLOUDFORGE_REQUIRE_DATA(pcd_path, base + ".pcd");
    const Image depth = read_image(depth_path);
    const Image rgb = read_image(rgb_path);
    ASSERT_EQ(depth.type, PixelType::UInt16);
    ASSERT_EQ(rgb.channels, 3u);
    const PointCloud ours =
        rgbd_to_cloud(depth, &rgb, calibration.depth, {.depth_scale = calibration.depth_scale});
    const PointCloud pcl = read_pcd(pcd_path);
    ASSERT_EQ(ours.width, pcl.width);
    ASSERT_EQ(ours.height, pcl.height);
    ASSERT_EQ(ours.size(), pcl.size());
    ASSERT_TRUE(pcl.has_colors());
    std::size_t nan_mismatches = 0, colour_mismatches = 0, valid = 0;
    float max_difference = 0;
    for (std::size_t i = 0; i < ours.size(); ++i) {
      const bool ours_valid = is_finite(ours.points[i]), pcl_valid = is_finite(pcl.points[i]);
      if (ours_valid != pcl_valid) ++nan_mismatches;
      if (ours.colors[i] != pcl.colors[i]) ++colour_mismatches;
      if (!ours_valid || !pcl_valid) continue;
      ++valid;
      max_difference =
          std::max(max_difference, (ours.points[i] - pcl.points[i]).cwiseAbs().maxCoeff());
    }
    EXPECT_EQ(nan_mismatches, 0u);
    EXPECT_EQ(colour_mismatches, 0u);
    EXPECT_GT(valid, 250000u);
    EXPECT_EQ(max_difference, 0.0f) << "PCL's float arithmetic is reproduced exactly";
  }
}

TEST(RgbdGrabberFrames, DepthTiffRoundTripsThroughTheCloudAndPng) {
  CLOUDFORGE_REQUIRE_DATA(depth_path, "rgbd/frame_20121214T142255.814212_depth.tiff");
  CLOUDFORGE_REQUIRE_DATA(calibration_path, "rgbd/intrinsics.xml");
  const Image depth = read_image(depth_path);
  const RgbdCalibration calibration = read_rgbd_calibration(calibration_path);
  const Image back = cloud_to_depth_image(rgbd_to_cloud(depth, nullptr, calibration.depth));
  EXPECT_TRUE(back.data == depth.data);
  test::TempDir dir;
  write_image(dir.file("depth.png"), back);
  EXPECT_TRUE(read_image(dir.file("depth.png")).data == depth.data);
}
