// organized_fast_mesh on the real organized PCDs (the RGB-D frames and the stereo table scene,
// from $CLOUDFORGE_DATA; skipped without it): face counts from the validity mask, no face on an
// invalid pixel, the limits only ever remove faces, colours carried. The counts against PCL's
// OrganizedFastMesh are in bench/compare_organized_mesh.sh.
#include <string>

#include <gtest/gtest.h>

#include "cloudforge/io/io.hpp"
#include "cloudforge/surface/organized_mesh.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

// 2 per quad of four valid pixels, 1 per quad of three.
std::size_t mask_faces(const PointCloud& c) {
  std::size_t faces = 0;
  for (std::size_t y = 0; y + 1 < c.height; ++y) {
    for (std::size_t x = 0; x + 1 < c.width; ++x) {
      const std::size_t i = y * c.width + x, d = i + c.width;
      const int valid = is_finite(c.points[i]) + is_finite(c.points[i + 1]) +
                        is_finite(c.points[d]) + is_finite(c.points[d + 1]);
      faces += valid == 4 ? 2 : valid == 3 ? 1 : 0;
    }
  }
  return faces;
}

void check_real_frame(const std::string& path) {
  const PointCloud cloud = read_point_cloud(path);
  ASSERT_TRUE(cloud.is_organized()) << path;
  ASSERT_TRUE(cloud.has_colors()) << path;
  const std::size_t expected = mask_faces(cloud);
  ASSERT_GT(expected, cloud.size() / 2) << path;

  const auto all = organized_fast_mesh(cloud, {.shadow_angle_deg = 0, .pixel_indices = true});
  EXPECT_EQ(all.mesh.triangles.size(), expected) << path;
  for (const Triangle& f : all.mesh.triangles) {
    for (std::uint32_t v : f) ASSERT_TRUE(is_finite(cloud.points[v])) << path;
  }

  // The default (15 degree shadow test) and a Kinect-like depth-squared edge limit: only ever
  // fewer faces, every rejected one counted and stored.
  for (const OrganizedMeshOptions& o : {OrganizedMeshOptions{.store_shadowed = true},
                                        {.max_edge_length = 0.01,
                                        .max_edge_length_per_depth2 = 0.01,
                                        .shadow_angle_deg = 0,
                                        .store_shadowed = true}}) {
    const auto r = organized_fast_mesh(cloud, o);
    EXPECT_EQ(r.mesh.triangles.size() + r.shadowed.size(), expected) << path;
    EXPECT_GT(r.shadowed.size(), 0U) << path;
    EXPECT_LT(r.shadowed.size(), expected / 5) << path;
    EXPECT_EQ(r.mesh.vertex_colors.size(), r.mesh.vertices.size());
    for (std::size_t v = 0; v < r.mesh.vertices.size(); v += 97) {
      ASSERT_EQ(r.mesh.vertex_colors[v], cloud.colors[r.vertex_pixels[v]]);
    }
    EXPECT_NO_THROW(r.mesh.validate());
  }
}

TEST(OrganizedMeshData, RgbdFrames) {
  for (const char* frame : {"frame_20121214T142255.814212", "frame_20121214T142256.068683",
                            "frame_20121214T142256.332395"}) {
    CLOUDFORGE_REQUIRE_DATA(path, std::string("rgbd/") + frame + ".pcd");
    check_real_frame(path);
  }
}

TEST(OrganizedMeshData, StereoTableScene) {
  CLOUDFORGE_REQUIRE_DATA(path, "clouds/table_scene_mug_stereo_textured.pcd");
  check_real_frame(path);
}

}  // namespace
}  // namespace cloudforge
