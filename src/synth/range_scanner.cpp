#include "cloudforge/synth/range_scanner.hpp"

#include <cmath>
#include <limits>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/core/transform.hpp"
#include "synth/counter_random.hpp"
#include "synth/pinhole_rays.hpp"

namespace cloudforge {
namespace {

struct Hit {
  double t = std::numeric_limits<double>::infinity();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  std::uint8_t object = 0;
};

struct Ray {
  Eigen::Vector3d origin, dir;
  Eigen::Vector3d at(double t) const { return origin + t * dir; }
};

void keep_nearest(Hit& best, double t, const Eigen::Vector3d& n, std::uint8_t object) {
  if (t > 1e-6 && t < best.t) best = {t, n, object};
}

// Horizontal plane z = 0 limited to |x|, |y| <= 4.
void hit_floor(const Ray& r, Hit& h) {
  if (std::abs(r.dir.z()) < 1e-12) return;
  const double t = -r.origin.z() / r.dir.z();
  const Eigen::Vector3d p = r.at(t);
  if (std::abs(p.x()) <= 4 && std::abs(p.y()) <= 4) keep_nearest(h, t, {0, 0, 1}, 1);
}

// Vertical plane y = 3 for |x| <= 4, 0 <= z <= 2.5, facing -y.
void hit_wall(const Ray& r, Hit& h) {
  if (std::abs(r.dir.y()) < 1e-12) return;
  const double t = (3.0 - r.origin.y()) / r.dir.y();
  const Eigen::Vector3d p = r.at(t);
  if (std::abs(p.x()) <= 4 && p.z() >= 0 && p.z() <= 2.5) keep_nearest(h, t, {0, -1, 0}, 2);
}

void hit_box(const Ray& r, Hit& h, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  double t0 = -std::numeric_limits<double>::infinity(),
         t1 = std::numeric_limits<double>::infinity();
  int axis = 0;
  double sign = 1;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(r.dir[a]) < 1e-12) {
      if (r.origin[a] < lo[a] || r.origin[a] > hi[a]) return;
      continue;
    }
    double ta = (lo[a] - r.origin[a]) / r.dir[a], tb = (hi[a] - r.origin[a]) / r.dir[a];
    double s = -1;  // entering through the low face
    if (ta > tb) std::swap(ta, tb), s = 1;
    if (ta > t0) t0 = ta, axis = a, sign = s;
    t1 = std::min(t1, tb);
  }
  if (t0 > t1) return;
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  n[axis] = sign;
  keep_nearest(h, t0, n, 3);
}

void hit_sphere(const Ray& r, Hit& h, const Eigen::Vector3d& c, double radius) {
  const Eigen::Vector3d oc = r.origin - c;
  const double b = oc.dot(r.dir), q = oc.squaredNorm() - radius * radius;
  const double disc = b * b - q;
  if (disc < 0) return;
  const double t = -b - std::sqrt(disc);
  keep_nearest(h, t, (r.at(t) - c) / radius, 4);
}

// Vertical cylinder side (no caps needed: its top is above the sensor's horizon rarely seen).
void hit_cylinder(const Ray& r, Hit& h, const Eigen::Vector2d& c, double radius, double top) {
  const Eigen::Vector2d o(r.origin.x() - c.x(), r.origin.y() - c.y());
  const Eigen::Vector2d d(r.dir.x(), r.dir.y());
  const double a = d.squaredNorm();
  if (a < 1e-12) return;
  const double b = o.dot(d), q = o.squaredNorm() - radius * radius;
  const double disc = b * b - a * q;
  if (disc < 0) return;
  const double t = (-b - std::sqrt(disc)) / a;
  const Eigen::Vector3d p = r.at(t);
  if (p.z() < 0 || p.z() > top) return;
  keep_nearest(h, t, Eigen::Vector3d(p.x() - c.x(), p.y() - c.y(), 0) / radius, 5);
}

Hit cast(const Ray& r) {
  Hit h;
  hit_floor(r, h);
  hit_wall(r, h);
  hit_box(r, h, {-1.6, -0.4, 0.0}, {-0.7, 0.5, 0.9});
  hit_sphere(r, h, {0.9, 0.6, 0.55}, 0.55);
  hit_cylinder(r, h, {0.4, -1.3}, 0.3, 1.2);
  return h;
}

constexpr Rgb8 kColors[] = {{0, 0, 0},     {150, 140, 120}, {200, 200, 190},
                            {180, 60, 40}, {40, 120, 200},  {60, 170, 70}};

}  // namespace

Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                          const Eigen::Vector3d& up) {
  const Eigen::Vector3d forward = (target - eye).normalized();
  Eigen::Vector3d right = forward.cross(up);
  if (right.norm() < 1e-9) {
    // Looking along `up`: any image x axis perpendicular to the view will do.
    right = std::abs(forward.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    right -= forward * forward.dot(right);
  }
  right.normalize();
  const Eigen::Vector3d down = forward.cross(right);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = right;
  pose.linear().col(1) = down;
  pose.linear().col(2) = forward;
  pose.translation() = eye;
  return pose;
}

std::vector<Eigen::Isometry3d> sample_scene_viewpoints(std::size_t count) {
  std::vector<Eigen::Isometry3d> poses;
  for (std::size_t i = 0; i < count; ++i) {
    // Spread over the half circle in front of the wall so every scan sees most objects.
    const double angle =
        -M_PI / 2 +
        (count > 1 ? (static_cast<double>(i) / static_cast<double>(count - 1) - 0.5) : 0) * 1.6;
    const Eigen::Vector3d eye(4.5 * std::cos(angle), 4.5 * std::sin(angle), 1.6);
    poses.push_back(look_at(eye, {0, 0, 0.5}));
  }
  return poses;
}

Eigen::Isometry3d level_scanner_frame(const Eigen::Isometry3d& sensor_to_world) {
  const Eigen::Vector3d view = sensor_to_world.linear().col(2);
  Eigen::Vector3d x(view.x(), view.y(), 0);
  x = x.norm() > 1e-9 ? x.normalized() : Eigen::Vector3d::UnitX();
  Eigen::Isometry3d frame = Eigen::Isometry3d::Identity();
  frame.linear().col(0) = x;
  frame.linear().col(1) = Eigen::Vector3d::UnitZ().cross(x);
  frame.linear().col(2) = Eigen::Vector3d::UnitZ();
  frame.translation() = sensor_to_world.translation();
  return frame;
}

Eigen::Isometry3d to_scanner_frame(PointCloud& scan) {
  const Eigen::Isometry3d frame = level_scanner_frame(scan.sensor_pose.cast<double>());
  transform_in_place(scan, frame.inverse());
  return frame;
}

PointCloud scan_sample_scene(const RangeScanOptions& o) {
  synth::detail::check_scan_options(o);
  const synth::detail::PinholeRays rays(o);
  const std::size_t n = static_cast<std::size_t>(o.width) * o.height;
  const float nan = std::numeric_limits<float>::quiet_NaN();

  PointCloud cloud;
  cloud.points.assign(n, Eigen::Vector3f::Constant(nan));
  cloud.normals.assign(n, Eigen::Vector3f::Constant(nan));
  cloud.colors.assign(n, Rgb8{});
  cloud.intensity.assign(n, 0.0f);
  Attribute& object = cloud.extra.add("object", ScalarType::UInt8, 1, n);

  parallel_for(o.height, 4, [&](std::size_t row_begin, std::size_t row_end) {
    for (std::size_t v = row_begin; v < row_end; ++v) {
      for (std::size_t u = 0; u < o.width; ++u) {
        const std::size_t i = v * o.width + u;
        const Ray ray{rays.origin(), rays.direction(u, v)};
        const Hit hit = cast(ray);
        if (hit.object == 0 || hit.t > o.max_range) continue;
        const double t = synth::detail::measured_range(o, i, hit.t);
        const double cos_incidence = std::abs(hit.normal.dot(ray.dir));
        cloud.points[i] = ray.at(t).cast<float>();
        cloud.normals[i] = hit.normal.cast<float>();
        cloud.colors[i] = kColors[hit.object];
        cloud.intensity[i] = synth::detail::scan_intensity(cos_incidence, t);
        object.bytes[i] = std::byte{hit.object};
      }
    }
  });
  cloud.width = o.width;
  cloud.height = o.height;
  cloud.sensor_pose = o.sensor_to_world.cast<float>();
  return cloud;
}

}  // namespace cloudforge
