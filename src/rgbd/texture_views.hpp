#pragma once
// What texture projection shares (private to rgbd/): view checks, the depth test, sampling.
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cloudforge/core/camera.hpp"
#include "cloudforge/core/image.hpp"
#include "cloudforge/core/triangle_mesh.hpp"
#include "cloudforge/rgbd/rasterize.hpp"
#include "cloudforge/rgbd/texture_projection.hpp"

namespace cloudforge::rgbd::detail {

// Throws InvalidArgument unless the mesh is valid with triangles and every view is usable.
void check_views(const TriangleMesh& mesh, std::span<const Image> images,
                 std::span<const Camera> cameras);
void check_visibility_options(const VisibilityOptions& options);

// One camera with its z-buffer, for depth tests.
struct ViewDepth {
  const PinholeIntrinsics* intrinsics = nullptr;
  Eigen::Isometry3d world_to_camera;
  Eigen::Vector3d centre;  // the camera centre in world coordinates
  MeshRaster raster;
  double relative = 0, absolute = 0;  // the visibility tolerance
};
ViewDepth make_view_depth(const TriangleMesh& mesh, const Camera& camera,
                          const VisibilityOptions& options, const MeshRaster* raster);

// The image position (pixel centres at integers) of a world point when it passes the depth test
// against one of the four z-buffer pixels around it; nullopt when it is hidden, behind or outside
// the image.
struct VisiblePoint {
  Eigen::Vector2d uv;
  std::uint8_t mask = 0;  // bit k: pixel (floor(u) + (k & 1), floor(v) + (k >> 1)) passed
};
std::optional<VisiblePoint> visible_at(const ViewDepth& view, const Eigen::Vector3d& world);

// Bilinear RGB sample at the point's position from only the pixels that passed the depth test
// (weights renormalised), so no colour of an occluder or the background leaks in.
Eigen::Vector3f sample_visible(const Image& image, const VisiblePoint& point);

// Per pixel, the distance in pixels (3-4 chamfer / 3) to the nearest empty pixel, depth
// discontinuity (a 4-neighbour's depth differs by more than the tolerance) or image border.
std::vector<float> discontinuity_distance(const ViewDepth& view);

// Bilinear RGB sample (0..255) at image position (x, y), clamped to the image; grey replicated,
// alpha ignored.
Eigen::Vector3f sample_rgb(const Image& image, double x, double y);

// Unit face normals (zero for degenerate faces).
std::vector<Eigen::Vector3f> face_normals(const TriangleMesh& mesh);

std::uint8_t to_byte(float value);

}  // namespace cloudforge::rgbd::detail
