// Visibility of vertices and faces through a z-buffer, and the view helpers texture projection
// shares.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/rgbd/texture_projection.hpp"
#include "rgbd/raster_checks.hpp"
#include "rgbd/texture_views.hpp"

namespace cloudforge {
namespace rgbd::detail {

void check_views(const TriangleMesh& mesh, std::span<const Image> images,
                 std::span<const Camera> cameras) {
  mesh.validate();
  if (mesh.triangles.empty()) throw InvalidArgument("mesh", "has no triangles");
  if (images.empty()) throw InvalidArgument("images", "none given: need at least one view");
  if (images.size() != cameras.size()) {
    throw InvalidArgument("cameras", std::to_string(cameras.size()) + " cameras for " +
                                         std::to_string(images.size()) +
                                         " images: need one camera per image");
  }
  for (std::size_t i = 0; i < images.size(); ++i) {
    const std::string index = "[" + std::to_string(i) + "]";
    const Image& image = images[i];
    const PinholeIntrinsics& k = cameras[i].intrinsics;
    check_raster_camera(k, ("cameras" + index + ".intrinsics").c_str());
    check_rigid_pose(cameras[i].camera_to_world, ("cameras" + index + ".camera_to_world").c_str());
    if (image.type != PixelType::UInt8 || image.channels == 2 || image.empty() ||
        image.data.size() != image.row_bytes() * image.height) {
      throw InvalidArgument("images" + index, "must be an 8-bit grey, RGB or RGBA image");
    }
    if (image.width != k.width || image.height != k.height) {
      throw InvalidArgument("images" + index,
                            "is " + std::to_string(image.width) + " x " +
                                std::to_string(image.height) + " but its camera's intrinsics are " +
                                std::to_string(k.width) + " x " + std::to_string(k.height));
    }
  }
}

void check_visibility_options(const VisibilityOptions& options) {
  if (!std::isfinite(options.depth_tolerance_relative) || options.depth_tolerance_relative < 0) {
    throw InvalidArgument("depth_tolerance_relative", "must be finite and >= 0");
  }
  if (!std::isfinite(options.depth_tolerance_absolute) || options.depth_tolerance_absolute < 0) {
    throw InvalidArgument("depth_tolerance_absolute", "must be finite and >= 0 metres");
  }
}

ViewDepth make_view_depth(const TriangleMesh& mesh, const Camera& camera,
                          const VisibilityOptions& options, const MeshRaster* raster) {
  mesh.validate();
  check_visibility_options(options);
  ViewDepth view;
  view.intrinsics = &camera.intrinsics;
  check_rigid_pose(camera.camera_to_world, "camera_to_world");
  view.world_to_camera = camera.camera_to_world.inverse(Eigen::Isometry);
  view.centre = camera.camera_to_world.translation();
  view.relative = options.depth_tolerance_relative;
  view.absolute = options.depth_tolerance_absolute;
  if (raster != nullptr) {
    if (raster->width != camera.intrinsics.width || raster->height != camera.intrinsics.height ||
        raster->depth.size() != static_cast<std::size_t>(raster->width) * raster->height) {
      throw InvalidArgument("raster", "is not of the camera's image size");
    }
    view.raster.width = raster->width, view.raster.height = raster->height;
    view.raster.depth = raster->depth;
    view.raster.triangle = raster->triangle;
  } else {
    RasterOptions r = options.raster;
    r.barycentrics = false;
    view.raster = rasterize_mesh(mesh, camera.intrinsics, camera.camera_to_world, r);
  }
  return view;
}

std::optional<VisiblePoint> visible_at(const ViewDepth& view, const Eigen::Vector3d& world) {
  const Eigen::Vector3d p = view.world_to_camera * world;
  if (!p.allFinite() || !(p.z() > 0)) return std::nullopt;
  const PinholeIntrinsics& k = *view.intrinsics;
  VisiblePoint out;
  out.uv = {k.fx * p.x() / p.z() + k.cx, k.fy * p.y() / p.z() + k.cy};
  if (!(out.uv.x() > -0.5 && out.uv.y() > -0.5 && out.uv.x() < k.width - 0.5 &&
        out.uv.y() < k.height - 0.5)) {
    return std::nullopt;  // outside the image
  }
  // Any of the (up to four) pixels around the projection: a vertex on the mesh's silhouette
  // still has a covered pixel beside it.
  const double u0 = std::floor(out.uv.x()), v0 = std::floor(out.uv.y());
  const double tolerance = view.relative * p.z() + view.absolute;
  for (int bit = 0; bit < 4; ++bit) {
    const double u = u0 + (bit & 1), v = v0 + (bit >> 1);
    if (!(u >= 0 && v >= 0 && u < k.width && v < k.height)) continue;
    const float d =
        view.raster
            .depth[view.raster.index(static_cast<std::uint32_t>(u), static_cast<std::uint32_t>(v))];
    if (std::isfinite(d) && std::fabs(p.z() - d) <= tolerance) {
      out.mask = static_cast<std::uint8_t>(out.mask | (1 << bit));
    }
  }
  if (out.mask == 0) return std::nullopt;
  return out;
}

Eigen::Vector3f sample_visible(const Image& image, const VisiblePoint& point) {
  const double u0 = std::floor(point.uv.x()), v0 = std::floor(point.uv.y());
  const double ax = point.uv.x() - u0, ay = point.uv.y() - v0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double total = 0;
  for (int bit = 0; bit < 4; ++bit) {
    if ((point.mask & (1 << bit)) == 0) continue;
    const double w = ((bit & 1) ? ax : 1 - ax) * ((bit >> 1) ? ay : 1 - ay);
    const auto x = static_cast<std::uint32_t>(u0 + (bit & 1)),
               y = static_cast<std::uint32_t>(v0 + (bit >> 1));
    Eigen::Vector3d c;
    if (image.channels < 3) {
      c.setConstant(image.at<std::uint8_t>(x, y, 0));
    } else {
      c = {static_cast<double>(image.at<std::uint8_t>(x, y, 0)),
           static_cast<double>(image.at<std::uint8_t>(x, y, 1)),
           static_cast<double>(image.at<std::uint8_t>(x, y, 2))};
    }
    sum += w * c, total += w;
  }
  if (!(total > 1e-12)) {  // the projection sits on a passing pixel's far side: take it whole
    for (int bit = 0; bit < 4; ++bit) {
      if ((point.mask & (1 << bit)) == 0) continue;
      VisiblePoint single{Eigen::Vector2d(u0 + (bit & 1), v0 + (bit >> 1)), 1};
      return sample_visible(image, single);
    }
  }
  return (sum / total).cast<float>();
}

std::vector<float> discontinuity_distance(const ViewDepth& view) {
  const MeshRaster& r = view.raster;
  const std::int64_t w = r.width, h = r.height;
  constexpr std::int32_t kFar = std::numeric_limits<std::int32_t>::max() / 2;
  std::vector<std::int32_t> d(r.depth.size(), kFar);
  auto depth = [&](std::int64_t x, std::int64_t y) {
    return r.depth[static_cast<std::size_t>(y * w + x)];
  };
  auto is_edge = [&](std::int64_t x, std::int64_t y) {
    const float z = depth(x, y);
    if (!std::isfinite(z) || x == 0 || y == 0 || x == w - 1 || y == h - 1) return true;
    const double tolerance = view.relative * z + view.absolute;
    for (auto [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
      const float n = depth(x + dx, y + dy);
      if (!std::isfinite(n) || std::fabs(n - z) > tolerance) return true;
    }
    return false;
  };
  for (std::int64_t y = 0; y < h; ++y) {
    for (std::int64_t x = 0; x < w; ++x) {
      if (is_edge(x, y)) d[static_cast<std::size_t>(y * w + x)] = 0;
    }
  }
  // Two-pass 3-4 chamfer distance transform.
  auto relax = [&](std::int64_t x, std::int64_t y, std::int64_t nx, std::int64_t ny,
                   std::int32_t cost) {
    if (nx < 0 || ny < 0 || nx >= w || ny >= h) return;
    std::int32_t& here = d[static_cast<std::size_t>(y * w + x)];
    here = std::min(here, d[static_cast<std::size_t>(ny * w + nx)] + cost);
  };
  for (std::int64_t y = 0; y < h; ++y) {
    for (std::int64_t x = 0; x < w; ++x) {
      relax(x, y, x - 1, y, 3), relax(x, y, x, y - 1, 3);
      relax(x, y, x - 1, y - 1, 4), relax(x, y, x + 1, y - 1, 4);
    }
  }
  for (std::int64_t y = h - 1; y >= 0; --y) {
    for (std::int64_t x = w - 1; x >= 0; --x) {
      relax(x, y, x + 1, y, 3), relax(x, y, x, y + 1, 3);
      relax(x, y, x + 1, y + 1, 4), relax(x, y, x - 1, y + 1, 4);
    }
  }
  std::vector<float> out(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) out[i] = static_cast<float>(d[i]) / 3.0f;
  return out;
}

Eigen::Vector3f sample_rgb(const Image& image, double x, double y) {
  const double fx = std::clamp(x, 0.0, image.width - 1.0);
  const double fy = std::clamp(y, 0.0, image.height - 1.0);
  const auto x0 = static_cast<std::uint32_t>(std::floor(fx));
  const auto y0 = static_cast<std::uint32_t>(std::floor(fy));
  const std::uint32_t x1 = std::min(x0 + 1, image.width - 1),
                      y1 = std::min(y0 + 1, image.height - 1);
  const float ax = static_cast<float>(fx - x0), ay = static_cast<float>(fy - y0);
  auto pixel = [&](std::uint32_t px, std::uint32_t py) {
    if (image.channels < 3) {
      const float g = image.at<std::uint8_t>(px, py, 0);
      return Eigen::Vector3f(g, g, g);
    }
    return Eigen::Vector3f(image.at<std::uint8_t>(px, py, 0), image.at<std::uint8_t>(px, py, 1),
                           image.at<std::uint8_t>(px, py, 2));
  };
  return (1 - ay) * ((1 - ax) * pixel(x0, y0) + ax * pixel(x1, y0)) +
         ay * ((1 - ax) * pixel(x0, y1) + ax * pixel(x1, y1));
}

std::vector<Eigen::Vector3f> face_normals(const TriangleMesh& mesh) {
  std::vector<Eigen::Vector3f> normals(mesh.triangles.size());
  parallel_for(normals.size(), 4096, [&](std::size_t b, std::size_t e) {
    for (std::size_t t = b; t < e; ++t) {
      const auto& tri = mesh.triangles[t];
      const Eigen::Vector3d a = mesh.vertices[tri[0]].cast<double>();
      const Eigen::Vector3d n = (mesh.vertices[tri[1]].cast<double>() - a)
                                    .cross(mesh.vertices[tri[2]].cast<double>() - a);
      const double length = n.norm();
      normals[t] = length > 0 && std::isfinite(length) ? Eigen::Vector3f((n / length).cast<float>())
                                                       : Eigen::Vector3f::Zero();
    }
  });
  return normals;
}

std::uint8_t to_byte(float value) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(value, 0.0f, 255.0f)));
}

}  // namespace rgbd::detail

std::vector<std::uint8_t> visible_vertices(const TriangleMesh& mesh, const Camera& camera,
                                           const VisibilityOptions& options,
                                           const MeshRaster* raster) {
  const rgbd::detail::ViewDepth view = rgbd::detail::make_view_depth(mesh, camera, options, raster);
  std::vector<std::uint8_t> out(mesh.vertices.size(), 0);
  parallel_for(out.size(), 4096, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      out[i] = rgbd::detail::visible_at(view, mesh.vertices[i].cast<double>()).has_value();
    }
  });
  return out;
}

std::vector<std::uint8_t> visible_faces(const TriangleMesh& mesh, const Camera& camera,
                                        const VisibilityOptions& options,
                                        const MeshRaster* raster) {
  const rgbd::detail::ViewDepth view = rgbd::detail::make_view_depth(mesh, camera, options, raster);
  const std::vector<Eigen::Vector3f> normals = rgbd::detail::face_normals(mesh);
  std::vector<std::uint8_t> out(mesh.triangles.size(), 0);
  parallel_for(out.size(), 2048, [&](std::size_t b, std::size_t e) {
    for (std::size_t t = b; t < e; ++t) {
      const auto& tri = mesh.triangles[t];
      Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
      bool visible = true;
      for (std::uint32_t v : tri) {
        const Eigen::Vector3d p = mesh.vertices[v].cast<double>();
        centroid += p / 3.0;
        visible = visible && rgbd::detail::visible_at(view, p).has_value();
      }
      visible = visible && normals[t].cast<double>().dot(view.centre - centroid) > 0 &&
                rgbd::detail::visible_at(view, centroid).has_value();
      out[t] = visible;
    }
  });
  return out;
}

}  // namespace cloudforge
