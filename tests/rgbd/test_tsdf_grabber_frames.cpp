// The three PCL grabber frames in $CLOUDFORGE_DATA/rgbd (a nearly static Kinect) fused with
// identity poses: one coloured mesh lying on the first frame's points.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "cloudforge/io/image/image_io.hpp"
#include "cloudforge/rgbd/intrinsics.hpp"
#include "cloudforge/rgbd/rgbd_to_cloud.hpp"
#include "cloudforge/rgbd/tsdf_volume.hpp"
#include "cloudforge/search/kdtree.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

TEST(TsdfGrabberFrames, FusedMeshLiesOnTheFirstFrame) {
  CLOUDFORGE_REQUIRE_DATA(calibration_path, "rgbd/intrinsics.xml");
  const RgbdCalibration calibration =
      read_rgbd_calibration(calibration_path, {.width = 640, .height = 480});
  const TsdfOptions options{.voxel_length = 0.01,
                            .sdf_trunc = 0.04,
                            .depth_scale = calibration.depth_scale,
                            .max_depth = 3.0};
  TsdfVolume volume(options);
  std::vector<Eigen::Vector3f> first;
  for (const char* stamp :
       {"20121214T142255.814212", "20121214T142256.068683", "20121214T142256.332395"}) {
    const std::string base = "rgbd/frame_" + std::string(stamp);
    CLOUDFORGE_REQUIRE_DATA(depth_path, base + "_depth.tiff");
    CLOUDFORGE_REQUIRE_DATA(rgb_path, base + "_rgb.tiff");
    const Image depth = read_image(depth_path);
    const Image rgb = read_image(rgb_path);
    volume.integrate(depth, &rgb, calibration.depth, Eigen::Isometry3d::Identity());
    if (!first.empty()) continue;
    const PointCloud cloud =
        rgbd_to_cloud(depth, nullptr, calibration.depth,
                      {.depth_scale = calibration.depth_scale, .max_depth = options.max_depth});
    for (const Eigen::Vector3f& p : cloud.points) {
      if (p.allFinite()) first.push_back(p);
    }
  }
  const TriangleMesh mesh = volume.extract_mesh();
  ASSERT_GT(mesh.triangles.size(), 10000u);
  ASSERT_NO_THROW(mesh.validate());
  ASSERT_EQ(mesh.vertex_colors.size(), mesh.vertices.size());
  const KdTree tree(first);
  std::vector<Neighbor> nearest;
  std::vector<double> distances;
  for (const Eigen::Vector3f& v : mesh.vertices) {
    tree.knn(v, 1, nearest);
    distances.push_back(std::sqrt(double(nearest[0].squared_distance)));
  }
  std::sort(distances.begin(), distances.end());
  const double median = distances[distances.size() / 2];
  const double p95 = distances[distances.size() * 95 / 100];
  EXPECT_LE(median, 0.5 * options.voxel_length);
  // Most of the rest is where depth jumps (the fused surface bridges foreground and background
  // within sdf_trunc, as Open3D's does) and far away, where Kinect depth steps are centimetres.
  EXPECT_LE(p95, 2 * options.voxel_length);
  EXPECT_LE(distances.back(), options.sdf_trunc + std::sqrt(3.0) * options.voxel_length);
}
