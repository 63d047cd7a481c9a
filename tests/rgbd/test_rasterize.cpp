// Z-buffer rasterization against closed-form depths, near-plane clipping, determinism, and
// RGB-D renders that rgbd_to_cloud turns back into points on the mesh.
#include "cloudforge/rgbd/rasterize.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/rgbd/rgbd_to_cloud.hpp"
#include "rgbd/texture_test_scene.hpp"
#include "support/meshes.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;
using cloudforge::test::look_at;
using cloudforge::test::test_intrinsics;

namespace {

// Distance from p to the plane of triangle t.
double plane_distance(const TriangleMesh& mesh, std::int32_t t, const Eigen::Vector3d& p) {
  const auto& tri = mesh.triangles[static_cast<std::size_t>(t)];
  const Eigen::Vector3d a = mesh.vertices[tri[0]].cast<double>();
  const Eigen::Vector3d n = (mesh.vertices[tri[1]].cast<double>() - a)
                                .cross(mesh.vertices[tri[2]].cast<double>() - a)
                                .normalized();
  return std::fabs(n.dot(p - a));
}

}  // namespace

TEST(Rasterize, FrontoParallelSquareHasExactDepthAndCoverage) {
  // The square [-0.5, 0.5]^2 at z = 2 in front of an identity camera: pixel (u, v) is covered
  // exactly when |u - cx| <= 0.5 f / 2 and |v - cy| <= 0.5 f / 2.
  TriangleMesh mesh = test::square_grid_mesh(0.5f, 1);
  for (auto& v : mesh.vertices) v.z() = 2.0f;
  const PinholeIntrinsics k = test_intrinsics(160, 120, 100);
  const MeshRaster r = rasterize_mesh(mesh, k, Eigen::Isometry3d::Identity());
  std::size_t covered = 0;
  for (std::uint32_t v = 0; v < r.height; ++v) {
    for (std::uint32_t u = 0; u < r.width; ++u) {
      const bool inside = std::fabs(u - k.cx) <= 25.0 && std::fabs(v - k.cy) <= 25.0;
      const std::size_t i = r.index(u, v);
      ASSERT_EQ(r.triangle[i] >= 0, inside) << u << " " << v;
      if (inside) {
        EXPECT_EQ(r.depth[i], 2.0f);
        ++covered;
      } else {
        EXPECT_TRUE(std::isnan(r.depth[i]));
      }
    }
  }
  EXPECT_EQ(covered, 50u * 50u);
}

TEST(Rasterize, TiltedPlaneDepthsAndBarycentricsMatchTheRay) {
  TriangleMesh mesh = test::square_grid_mesh(1.0f, 4);
  const PinholeIntrinsics k = test_intrinsics();
  const Eigen::Isometry3d pose = look_at({0.7, -1.2, 2.0}, {0.1, 0.0, 0.0});
  const MeshRaster r = rasterize_mesh(mesh, k, pose, {.barycentrics = true});
  std::size_t covered = 0;
  for (std::uint32_t v = 0; v < r.height; ++v) {
    for (std::uint32_t u = 0; u < r.width; ++u) {
      const std::size_t i = r.index(u, v);
      if (r.triangle[i] < 0) continue;
      ++covered;
      // The ray through (u, v) meets the plane z = 0 at camera depth z.
      const Eigen::Vector3d d =
          pose.linear() * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1);
      const double z = -pose.translation().z() / d.z();
      EXPECT_NEAR(r.depth[i], z, 2e-7 * z);
      const auto& tri = mesh.triangles[static_cast<std::size_t>(r.triangle[i])];
      const Eigen::Vector3f w = r.barycentric[i];
      const Eigen::Vector3f p = w[0] * mesh.vertices[tri[0]] + w[1] * mesh.vertices[tri[1]] +
                                w[2] * mesh.vertices[tri[2]];
      const Eigen::Vector3d ray_point = pose.translation() + z * d;
      EXPECT_LT((p.cast<double>() - ray_point).norm(), 1e-5);
      EXPECT_GE(w.minCoeff(), -1e-6f);
    }
  }
  EXPECT_GT(covered, 5000u);
}

TEST(Rasterize, NearerSurfaceWinsAndBackFacesCullOnAClosedBox) {
  TriangleMesh back = test::square_grid_mesh(3.0f, 2);  // fills the view
  for (auto& v : back.vertices) v.z() = 3.0f;
  TriangleMesh front = test::square_grid_mesh(0.2f, 1);
  for (auto& v : front.vertices) v.z() = 1.5f;
  TriangleMesh both = back;
  const auto offset = static_cast<std::uint32_t>(both.vertices.size());
  both.vertices.insert(both.vertices.end(), front.vertices.begin(), front.vertices.end());
  for (auto t : front.triangles)
    both.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  const PinholeIntrinsics k = test_intrinsics();
  const MeshRaster r = rasterize_mesh(both, k, Eigen::Isometry3d::Identity());
  const std::size_t centre = r.index(80, 60);
  EXPECT_FLOAT_EQ(r.depth[centre], 1.5f);
  EXPECT_GE(r.triangle[centre], static_cast<std::int32_t>(back.triangles.size()));
  EXPECT_FLOAT_EQ(r.depth[r.index(5, 5)], 3.0f);

  const TriangleMesh box = test::box_mesh({-0.5f, -0.5f, -0.5f}, {0.5f, 0.5f, 0.5f});
  const Eigen::Isometry3d pose = look_at({2.0, 1.5, 1.2}, {0, 0, 0});
  const MeshRaster all = rasterize_mesh(box, k, pose);
  const MeshRaster culled = rasterize_mesh(box, k, pose, {.cull_back_faces = true});
  EXPECT_EQ(all.triangle, culled.triangle);
  // Seen from inside, every face is a back face.
  const MeshRaster inside =
      rasterize_mesh(box, k, Eigen::Isometry3d::Identity(), {.cull_back_faces = true});
  EXPECT_EQ(std::count(inside.triangle.begin(), inside.triangle.end(), -1),
            static_cast<std::ptrdiff_t>(inside.triangle.size()));
}

TEST(Rasterize, TrianglesCrossingTheNearPlaneAreClipped) {
  // A floor y = 0.3 (camera frame, y down) from z = -5 (behind) to z = 8, as one big triangle
  // pair: every pixel below the horizon whose ray meets the floor within it is covered with the
  // ray's depth, and nothing is drawn nearer than the near plane.
  TriangleMesh floor;
  floor.vertices = {{-20, 0.3f, -5}, {20, 0.3f, -5}, {20, 0.3f, 8}, {-20, 0.3f, 8}};
  floor.triangles = {{0, 2, 1}, {0, 3, 2}};
  const PinholeIntrinsics k = test_intrinsics();
  const double near = 1.5;  // cuts rows below v = cy + 30
  const MeshRaster r =
      rasterize_mesh(floor, k, Eigen::Isometry3d::Identity(), {.near_plane = near});
  std::size_t covered = 0;
  for (std::uint32_t v = 0; v < r.height; ++v) {
    for (std::uint32_t u = 0; u < r.width; ++u) {
      const std::size_t i = r.index(u, v);
      const double dy = (v - k.cy) / k.fy;
      const double z = dy > 0 ? 0.3 / dy : -1;  // where the ray meets the floor
      const double x = z * (u - k.cx) / k.fx;
      const bool expected = z >= near && z < 8 && std::fabs(x) < 20;
      if (std::fabs(z - 8) < 0.05 || std::fabs(z - near) < 1e-3) continue;  // on a clip edge
      ASSERT_EQ(r.triangle[i] >= 0, expected) << u << " " << v << " z " << z;
      if (!expected) continue;
      ++covered;
      EXPECT_NEAR(r.depth[i], z, 1e-6 * z);
      EXPECT_GE(r.depth[i], near * (1 - 1e-6));
    }
  }
  EXPECT_GT(covered, 3000u);
  // Entirely behind the camera: nothing.
  TriangleMesh behind = floor;
  for (auto& p : behind.vertices) p.z() = -std::fabs(p.z()) - 1;
  const MeshRaster none = rasterize_mesh(behind, k, Eigen::Isometry3d::Identity());
  EXPECT_EQ(std::count(none.triangle.begin(), none.triangle.end(), -1),
            static_cast<std::ptrdiff_t>(none.triangle.size()));
}

TEST(Rasterize, SameBitsWhateverTheThreadCount) {
  const TriangleMesh sphere = test::icosphere(4, 1.0f);
  const PinholeIntrinsics k = test_intrinsics(320, 240, 300);
  const Eigen::Isometry3d pose = look_at({0.3, -2.5, 0.8}, {0, 0, 0});
  set_thread_limit(1);
  const MeshRaster one = rasterize_mesh(sphere, k, pose, {.barycentrics = true});
  set_thread_limit(0);
  const MeshRaster many = rasterize_mesh(sphere, k, pose, {.barycentrics = true});
  EXPECT_EQ(one.triangle, many.triangle);
  ASSERT_EQ(one.depth.size(), many.depth.size());
  EXPECT_EQ(std::memcmp(one.depth.data(), many.depth.data(), one.depth.size() * sizeof(float)), 0);
  EXPECT_EQ(std::memcmp(one.barycentric.data(), many.barycentric.data(),
                        one.barycentric.size() * sizeof(Eigen::Vector3f)),
            0);
  EXPECT_GT(std::count_if(one.triangle.begin(), one.triangle.end(), [](auto t) { return t >= 0; }),
            20000);
}

TEST(RenderRgbd, RgbdToCloudOfTheRenderLiesOnTheMesh) {
  TriangleMesh sphere = test::icosphere(3, 0.8f);
  sphere.vertex_colors.assign(sphere.vertices.size(), Rgb8{10, 200, 30});
  Camera camera{test_intrinsics(200, 150, 180), look_at({0.5, -2.0, 1.0}, {0, 0, 0})};
  for (PixelType type : {PixelType::Float32, PixelType::UInt16}) {
    SCOPED_TRACE(type == PixelType::Float32 ? "float metres" : "uint16 millimetres");
    const RenderedRgbd render = render_rgbd(sphere, camera, {.depth_type = type});
    const PointCloud cloud = rgbd_to_cloud(render.depth, &render.colour, camera.intrinsics);
    std::size_t valid = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const std::int32_t t = render.raster.triangle[i];
      ASSERT_EQ(std::isfinite(cloud.points[i].z()), t >= 0) << i;
      if (t < 0) {
        EXPECT_EQ(cloud.colors[i], (Rgb8{0, 0, 0}));
        continue;
      }
      ++valid;
      const Eigen::Vector3d p = camera.camera_to_world * cloud.points[i].cast<double>();
      const double z = cloud.points[i].z();
      // Float: within float rounding; millimetres: half a unit along a ray (cos >= 0.1 here).
      const double tolerance = type == PixelType::Float32 ? 1e-6 * z : 6e-4;
      EXPECT_LT(plane_distance(sphere, t, p), tolerance);
      EXPECT_EQ(cloud.colors[i], (Rgb8{10, 200, 30}));
    }
    EXPECT_GT(valid, 8000u);
  }
}

TEST(Rasterize, BadInputNamesTheArgument) {
  const TriangleMesh box = test::box_mesh({0, 0, 2}, {1, 1, 3});
  const PinholeIntrinsics k = test_intrinsics();
  Eigen::Isometry3d scaled = Eigen::Isometry3d::Identity();
  scaled.linear() *= 2.0;
  EXPECT_EQ(test::invalid_option_of([&] { rasterize_mesh(box, k, scaled); }), "camera_to_world");
  PinholeIntrinsics sizeless = k;
  sizeless.width = 0;
  EXPECT_EQ(test::invalid_option_of(
                [&] { rasterize_mesh(box, sizeless, Eigen::Isometry3d::Identity()); }),
            "intrinsics");
  PinholeIntrinsics distorted = k;
  distorted.k1 = 0.1;
  EXPECT_EQ(test::invalid_option_of(
                [&] { rasterize_mesh(box, distorted, Eigen::Isometry3d::Identity()); }),
            "intrinsics");
  EXPECT_EQ(test::invalid_option_of(
                [&] { rasterize_mesh(box, k, Eigen::Isometry3d::Identity(), {.near_plane = 0}); }),
            "near_plane");
  TriangleMesh broken = box;
  broken.triangles.push_back({0, 1, 99});
  EXPECT_NE(
      test::invalid_option_of([&] { rasterize_mesh(broken, k, Eigen::Isometry3d::Identity()); }),
      "no error");
  EXPECT_EQ(test::invalid_option_of([&] {
              render_rgbd(box, Camera{k, Eigen::Isometry3d::Identity()}, {.depth_scale = -1.0});
            }),
            "depth_scale");
}
