#pragma once
// Z-buffer rasterization of a triangle mesh through a pinhole camera, and RGB-D renders of it.
//
// Pixel (u = column, v = row) has its centre at integer coordinates, as rgbd_to_cloud: the ray
// through pixel (u, v) is ((u - cx) / fx, (v - cy) / fy, 1) in the camera frame (z forward, x
// right, y down). A pixel is covered by a triangle when its centre lies inside or on the
// triangle's projection (edges inclusive, so a closed mesh leaves no cracks); the nearest covering
// triangle wins, a depth tie going to the lower triangle index.
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cloudforge/core/camera.hpp"
#include "cloudforge/core/image.hpp"
#include "cloudforge/core/triangle_mesh.hpp"
#include "cloudforge/rgbd/intrinsics.hpp"

namespace cloudforge {

struct RasterOptions {
  // Metres, finite and > 0: triangles are clipped against the plane z = near_plane (the parts
  // nearer than it, or behind the camera, are cut away; the rest is drawn).
  double near_plane = 1e-3;
  double far_plane = 0;          // metres, >= 0: pixels deeper than this stay empty; 0 = no limit
  bool cull_back_faces = false;  // skip triangles whose corners run clockwise on screen
  bool barycentrics = false;     // also return each pixel's barycentric coordinates
};

// Per pixel, row-major (index v * width + u).
struct MeshRaster {
  std::uint32_t width = 0, height = 0;
  std::vector<float> depth;            // camera z in metres; NaN where no triangle covers
  std::vector<std::int32_t> triangle;  // the visible triangle's index, -1 where empty
  // When asked for: the perspective-correct weights of the visible triangle's three corners at
  // the pixel's centre (summing to 1; the surface point is sum w_i * vertex_i); NaN where empty.
  std::vector<Eigen::Vector3f> barycentric;

  std::size_t index(std::uint32_t u, std::uint32_t v) const {
    return static_cast<std::size_t>(v) * width + u;
  }
};

// Renders the mesh's depth and triangle ids into an intrinsics.width x intrinsics.height raster.
// Vertices go to the camera frame in double (camera_to_world inverted); depths are computed in
// double and stored as float. Parallel over bands of rows (each band draws its triangles in index
// order), so the result is the same bits whatever the thread count. Throws InvalidArgument for an
// invalid mesh ("mesh"), intrinsics without a size, with bad focal lengths or principal point, or
// distorted ("intrinsics"), a pose that is not rigid ("camera_to_world"), or options out of range.
// Cost: O(triangles + covered pixels), the raster's memory.
MeshRaster rasterize_mesh(const TriangleMesh& mesh, const PinholeIntrinsics& intrinsics,
                          const Eigen::Isometry3d& camera_to_world,
                          const RasterOptions& options = {});

// The colour of the surface at a pixel: the world point under the pixel centre, the triangle and
// its barycentric weights.
using SurfaceShader = std::function<Rgb8(const Eigen::Vector3f& world_point, std::uint32_t triangle,
                                         const Eigen::Vector3f& weights)>;

struct RenderOptions {
  RasterOptions raster;                      // barycentrics are computed whatever it says
  PixelType depth_type = PixelType::UInt16;  // UInt16 (units of depth_scale) or Float32
  // Metres per depth unit, finite and > 0; unset: 0.001 for UInt16 (millimetres), 1 for Float32.
  std::optional<double> depth_scale;
  Rgb8 background{0, 0, 0};  // colour of empty pixels
  // Unset: the mesh's vertex colours interpolated by the barycentric weights (rounded), white
  // when it has none.
  SurfaceShader shader;
};

struct RenderedRgbd {
  Image depth;   // one channel of depth_type; 0 where empty (or, UInt16, deeper than 65535 units)
  Image colour;  // 8-bit RGB
  MeshRaster raster;
};

// A depth + colour frame of the mesh seen by `camera`, so rgbd_to_cloud(depth, &colour,
// camera.intrinsics, {.depth_scale = ...}) gives points on the mesh (within float rounding for a
// Float32 depth; within half a depth unit along the ray for UInt16). Throws as rasterize_mesh,
// and InvalidArgument for a depth type or scale out of range. Parallel over rows, deterministic.
RenderedRgbd render_rgbd(const TriangleMesh& mesh, const Camera& camera,
                         const RenderOptions& options = {});

}  // namespace cloudforge
