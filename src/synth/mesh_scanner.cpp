#include "cloudforge/synth/mesh_scanner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "synth/counter_random.hpp"
#include "synth/pinhole_rays.hpp"

namespace cloudforge {
namespace {

Rgb8 interpolate_color(const TriangleMesh& mesh, const RayHit& hit) {
  const Triangle& f = mesh.triangles[hit.triangle];
  const double w[3] = {1 - hit.u - hit.v, hit.u, hit.v};
  double rgb[3] = {0, 0, 0};
  for (int k = 0; k < 3; ++k) {
    const Rgb8 c = mesh.vertex_colors[f[k]];
    rgb[0] += w[k] * c.r, rgb[1] += w[k] * c.g, rgb[2] += w[k] * c.b;
  }
  const auto byte = [](double x) {
    return static_cast<std::uint8_t>(std::lround(std::clamp(x, 0.0, 255.0)));
  };
  return {byte(rgb[0]), byte(rgb[1]), byte(rgb[2])};
}

}  // namespace

PointCloud scan_mesh(const TriangleMesh& mesh, const RangeScanOptions& options) {
  synth::detail::check_scan_options(options);  // before the build, which may take a while
  const TriangleBvh bvh(mesh);
  return scan_mesh(mesh, bvh, options);
}

PointCloud scan_mesh(const TriangleMesh& mesh, const TriangleBvh& bvh, const RangeScanOptions& o) {
  synth::detail::check_scan_options(o);
  if (!(o.max_range > 0)) throw InvalidArgument("max_range", "must be > 0 metres");
  const bool with_colors =
      !mesh.vertex_colors.empty() && mesh.vertex_colors.size() == mesh.vertices.size();
  const synth::detail::PinholeRays rays(o);
  const std::size_t n = static_cast<std::size_t>(o.width) * o.height;
  const float nan = std::numeric_limits<float>::quiet_NaN();

  PointCloud cloud;
  cloud.points.assign(n, Eigen::Vector3f::Constant(nan));
  cloud.normals.assign(n, Eigen::Vector3f::Constant(nan));
  if (with_colors) cloud.colors.assign(n, Rgb8{});
  cloud.intensity.assign(n, 0.0f);
  Attribute& triangle = cloud.extra.add("triangle", ScalarType::Int32, 1, n);
  const std::span<std::int32_t> triangle_ids = triangle.as<std::int32_t>();

  parallel_for(o.height, 4, [&](std::size_t row_begin, std::size_t row_end) {
    for (std::size_t v = row_begin; v < row_end; ++v) {
      for (std::size_t u = 0; u < o.width; ++u) {
        const std::size_t i = v * o.width + u;
        const Eigen::Vector3d dir = rays.direction(u, v);
        const std::optional<RayHit> hit = bvh.intersect(rays.origin(), dir, o.max_range);
        if (!hit) {
          triangle_ids[i] = -1;
          continue;
        }
        const double t = synth::detail::measured_range(o, i, hit->t);
        const double cos_incidence = std::abs(hit->normal.dot(dir));
        cloud.points[i] = (rays.origin() + t * dir).cast<float>();
        cloud.normals[i] = hit->normal.cast<float>();
        if (with_colors) cloud.colors[i] = interpolate_color(mesh, *hit);
        cloud.intensity[i] = synth::detail::scan_intensity(cos_incidence, t);
        triangle_ids[i] = static_cast<std::int32_t>(hit->triangle);
      }
    }
  });
  cloud.width = o.width;
  cloud.height = o.height;
  cloud.sensor_pose = o.sensor_to_world.cast<float>();
  return cloud;
}

std::vector<Eigen::Isometry3d> orbit_viewpoints(const Eigen::AlignedBox3d& box, std::size_t count,
                                                double distance_factor, double elevation_deg,
                                                double start_azimuth_deg,
                                                const Eigen::Vector3d& up) {
  if (box.isEmpty() || !box.min().allFinite() || !box.max().allFinite() ||
      !(box.diagonal().norm() > 0)) {
    throw InvalidArgument("box", "must be a finite box of nonzero size");
  }
  if (!(distance_factor > 0) || !std::isfinite(distance_factor)) {
    throw InvalidArgument("distance_factor", "must be a finite number > 0");
  }
  if (!(std::abs(elevation_deg) < 90)) {
    throw InvalidArgument("elevation_deg", "must be in (-90, 90) degrees");
  }
  if (!std::isfinite(start_azimuth_deg)) {
    throw InvalidArgument("start_azimuth_deg", "must be finite");
  }
  if (!up.allFinite() || up.norm() == 0) throw InvalidArgument("up", "must be a finite nonzero");
  const Eigen::Vector3d z = up.normalized();
  Eigen::Vector3d x = std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  x = (x - z * z.dot(x)).normalized();
  const Eigen::Vector3d y = z.cross(x);
  const Eigen::Vector3d centre = box.center();
  // The box's bounding sphere has radius half its diagonal.
  const double distance = distance_factor * 0.5 * box.diagonal().norm();
  const double elevation = elevation_deg * M_PI / 180.0;
  std::vector<Eigen::Isometry3d> poses;
  poses.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    const double azimuth =
        (start_azimuth_deg + 360.0 * static_cast<double>(i) / static_cast<double>(count)) * M_PI /
        180.0;
    const Eigen::Vector3d direction = std::cos(elevation) * std::cos(azimuth) * x +
                                      std::cos(elevation) * std::sin(azimuth) * y +
                                      std::sin(elevation) * z;
    poses.push_back(look_at(centre + distance * direction, centre, up));
  }
  return poses;
}

}  // namespace cloudforge
