// Depth + colour frames of a mesh from its raster: depth stored as rgbd_to_cloud reads it, colour
// from the vertex colours or a caller's shader.
#include <algorithm>
#include <cmath>
#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/rgbd/rasterize.hpp"

namespace cloudforge {
namespace {

Rgb8 interpolate_vertex_colours(const TriangleMesh& mesh, std::uint32_t t,
                                const Eigen::Vector3f& w) {
  if (mesh.vertex_colors.empty()) return {255, 255, 255};
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  for (std::size_t c = 0; c < 3; ++c) {
    const Rgb8 v = mesh.vertex_colors[mesh.triangles[t][c]];
    sum += w[static_cast<Eigen::Index>(c)] * Eigen::Vector3f(v.r, v.g, v.b);
  }
  auto byte = [](float x) {
    return static_cast<std::uint8_t>(std::lround(std::clamp(x, 0.0f, 255.0f)));
  };
  return {byte(sum.x()), byte(sum.y()), byte(sum.z())};
}

}  // namespace

RenderedRgbd render_rgbd(const TriangleMesh& mesh, const Camera& camera,
                         const RenderOptions& options) {
  if (options.depth_type != PixelType::UInt16 && options.depth_type != PixelType::Float32) {
    throw InvalidArgument("depth_type", "must be UInt16 or Float32");
  }
  const bool is_float = options.depth_type == PixelType::Float32;
  const double scale = options.depth_scale.value_or(is_float ? 1.0 : 0.001);
  if (!std::isfinite(scale) || !(scale > 0)) {
    throw InvalidArgument("depth_scale", "must be finite and > 0, got " + std::to_string(scale));
  }
  RasterOptions raster_options = options.raster;
  raster_options.barycentrics = true;
  RenderedRgbd out;
  out.raster = rasterize_mesh(mesh, camera.intrinsics, camera.camera_to_world, raster_options);
  const MeshRaster& r = out.raster;
  out.depth = Image::make(r.width, r.height, 1, options.depth_type);
  out.colour = Image::make(r.width, r.height, 3, PixelType::UInt8);
  parallel_for(r.height, 8, [&](std::size_t b, std::size_t e) {
    for (std::uint32_t v = static_cast<std::uint32_t>(b); v < e; ++v) {
      for (std::uint32_t u = 0; u < r.width; ++u) {
        const std::size_t i = r.index(u, v);
        Rgb8 c = options.background;
        const std::int32_t t = r.triangle[i];
        if (t >= 0) {
          const double units = r.depth[i] / scale;
          if (is_float) {
            out.depth.at<float>(u, v) = static_cast<float>(units);
          } else if (units < 65535.5) {
            out.depth.at<std::uint16_t>(u, v) = static_cast<std::uint16_t>(std::lround(units));
          }
          const auto tri = static_cast<std::uint32_t>(t);
          const Eigen::Vector3f& w = r.barycentric[i];
          if (options.shader) {
            Eigen::Vector3f p = Eigen::Vector3f::Zero();
            for (std::size_t k = 0; k < 3; ++k) {
              p += w[static_cast<Eigen::Index>(k)] * mesh.vertices[mesh.triangles[tri][k]];
            }
            c = options.shader(p, tri, w);
          } else {
            c = interpolate_vertex_colours(mesh, tri, w);
          }
        }
        out.colour.at<std::uint8_t>(u, v, 0) = c.r;
        out.colour.at<std::uint8_t>(u, v, 1) = c.g;
        out.colour.at<std::uint8_t>(u, v, 2) = c.b;
      }
    }
  });
  return out;
}

}  // namespace cloudforge
