// Real data: the first PCL grabber frame meshed (organized fast mesh of its cloud) and textured
// from its own colour image: every visible vertex takes the colour of its own pixel.
#include <gtest/gtest.h>

#include "cloudforge/io/image/image_io.hpp"
#include "cloudforge/rgbd/intrinsics.hpp"
#include "cloudforge/rgbd/rgbd_to_cloud.hpp"
#include "cloudforge/rgbd/texture_atlas.hpp"
#include "cloudforge/rgbd/texture_projection.hpp"
#include "cloudforge/surface/organized_mesh.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

TEST(TextureGrabberFrames, VisibleVerticesTakeTheirPixelsColour) {
  CLOUDFORGE_REQUIRE_DATA(calibration_path, "rgbd/intrinsics.xml");
  CLOUDFORGE_REQUIRE_DATA(depth_path, "rgbd/frame_20121214T142255.814212_depth.tiff");
  CLOUDFORGE_REQUIRE_DATA(rgb_path, "rgbd/frame_20121214T142255.814212_rgb.tiff");
  const RgbdCalibration calibration =
      read_rgbd_calibration(calibration_path, {.width = 640, .height = 480});
  const Image depth = read_image(depth_path);
  const Image rgb = read_image(rgb_path);
  const PointCloud cloud =
      rgbd_to_cloud(depth, &rgb, calibration.depth, {.depth_scale = calibration.depth_scale});
  // Vertex i is pixel i (NaN where the depth is invalid).
  const TriangleMesh mesh = organized_fast_mesh(cloud, {.pixel_indices = true}).mesh;
  ASSERT_EQ(mesh.vertices.size(), cloud.size());
  ASSERT_GT(mesh.triangles.size(), 100000u);
  const Camera camera{calibration.depth, Eigen::Isometry3d::Identity()};
  const VertexColorResult r =
      estimate_vertex_colors(mesh, std::span(&rgb, 1), std::span(&camera, 1), {.min_cosine = 0});
  std::vector<std::uint8_t> used(mesh.vertices.size(), 0);
  for (const Triangle& t : mesh.triangles) used[t[0]] = used[t[1]] = used[t[2]] = 1;
  std::size_t visible = 0, mismatches = 0, unused = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!used[i]) {
      ++unused;
      EXPECT_EQ(r.view[i], -1);
    }
    if (r.view[i] < 0) continue;
    ++visible;
    if (r.colors[i] != cloud.colors[i]) ++mismatches;
  }
  EXPECT_EQ(r.unseen, cloud.size() - visible);
  EXPECT_GE(r.unseen, unused);
  EXPECT_EQ(mismatches, 0u);
  EXPECT_GT(visible, 250000u);
  // The atlas of the frame: a face's centroid looks up (about) its pixels' colours.
  const TextureAtlasResult atlas =
      estimate_texture_atlas(mesh, std::span(&rgb, 1), std::span(&camera, 1));
  EXPECT_EQ(atlas.chart_count > 0, true);
  EXPECT_LT(atlas.unseen_faces, mesh.triangles.size() / 10);
}
