#pragma once
// What the rasterizer and texture tests share: look-at cameras and a smooth colour pattern
// defined on space, so the true colour of every surface point is known.
#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "cloudforge/core/camera.hpp"
#include "cloudforge/core/image.hpp"
#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/triangle_mesh.hpp"
#include "cloudforge/rgbd/rasterize.hpp"
#include "support/meshes.hpp"

namespace cloudforge::test {

// A camera at `eye` looking at `target` (z forward, y down, `up` roughly up in the image).
inline Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                                 const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ()) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = (-up).cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = x, pose.linear().col(1) = y, pose.linear().col(2) = z;
  pose.translation() = eye;
  return pose;
}

inline PinholeIntrinsics test_intrinsics(std::uint32_t width = 160, std::uint32_t height = 120,
                                         double focal = 150) {
  PinholeIntrinsics k;
  k.width = width, k.height = height, k.fx = k.fy = focal;
  k.cx = (width - 1) / 2.0, k.cy = (height - 1) / 2.0;
  return k;
}

// Smooth in every direction (so bilinear sampling errors stay small), 30..225 per channel.
inline Eigen::Vector3f pattern_value(const Eigen::Vector3f& p) {
  return {127.5f + 97.5f * std::sin(2.0f * p.x() + 0.5f * p.z()),
          127.5f + 97.5f * std::sin(1.7f * p.y() + 1.0f),
          127.5f + 97.5f * std::cos(1.3f * p.z() + 0.8f * p.x())};
}

inline Rgb8 pattern(const Eigen::Vector3f& p) {
  const Eigen::Vector3f c = pattern_value(p);
  auto byte = [](float x) {
    return static_cast<std::uint8_t>(std::lround(std::clamp(x, 0.f, 255.f)));
  };
  return {byte(c.x()), byte(c.y()), byte(c.z())};
}

// The camera's view of the mesh coloured by the pattern, scaled by `exposure`.
inline Image render_pattern(const TriangleMesh& mesh, const Camera& camera, float exposure = 1.0f) {
  RenderOptions options;
  options.shader = [exposure](const Eigen::Vector3f& p, std::uint32_t, const Eigen::Vector3f&) {
    const Eigen::Vector3f c = exposure * pattern_value(p);
    return Rgb8{static_cast<std::uint8_t>(std::lround(c.x())),
                static_cast<std::uint8_t>(std::lround(c.y())),
                static_cast<std::uint8_t>(std::lround(c.z()))};
  };
  return render_rgbd(mesh, camera, options).colour;
}

// A patterned plane z = 0 seen from 2.5 m above, and a red 0.3 m square hovering at z = 0.8
// between them: the occlusion scene of the texture tests. The plane's faces come first.
struct OccludedPlane {
  TriangleMesh mesh;
  std::size_t plane_vertices = 0, plane_faces = 0;
  Camera camera;
  Image image;  // the camera's view: the plane's pattern, the square red
};

inline OccludedPlane occluded_plane() {
  OccludedPlane s;
  s.mesh = square_grid_mesh(1.0f, 30);
  s.plane_vertices = s.mesh.vertices.size();
  s.plane_faces = s.mesh.triangles.size();
  const TriangleMesh occluder = square_grid_mesh(0.3f, 2);
  const auto offset = static_cast<std::uint32_t>(s.mesh.vertices.size());
  for (auto& p : occluder.vertices) s.mesh.vertices.push_back(p + Eigen::Vector3f(0.1f, 0, 0.8f));
  for (auto t : occluder.triangles)
    s.mesh.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  s.camera = Camera{test_intrinsics(240, 240, 200),
                    look_at({0, 0, 2.5}, {0, 0, 0}, Eigen::Vector3d::UnitY())};
  RenderOptions options;
  const std::size_t plane_faces = s.plane_faces;
  options.shader = [plane_faces](const Eigen::Vector3f& p, std::uint32_t t,
                                 const Eigen::Vector3f&) {
    return t >= plane_faces ? Rgb8{255, 0, 0} : pattern(p);
  };
  s.image = render_rgbd(s.mesh, s.camera, options).colour;
  return s;
}

}  // namespace cloudforge::test
