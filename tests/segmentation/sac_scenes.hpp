#pragma once
// Seeded synthetic scenes with known shapes for the sample consensus tests: `inliers` points on
// the shape (Gaussian noise `sigma` along the surface normal, exact normals) followed by
// `outliers` points uniform in the cube [-1, 1]^3 with random unit normals (30% of the total in
// the tests). Point i < inliers is on the shape.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <random>

#include <Eigen/Geometry>

#include "cloudforge/core/point_cloud.hpp"

namespace cloudforge::test {

// A surface sample: (u, v) uniform in [0, 1)^2 -> point and unit normal.
using SurfaceSample =
    std::function<void(double u, double v, Eigen::Vector3d& p, Eigen::Vector3d& n)>;

inline Eigen::Vector3d random_unit(std::mt19937& rng) {
  std::normal_distribution<double> g(0, 1);
  Eigen::Vector3d d(g(rng), g(rng), g(rng));
  return d.normalized();
}

inline PointCloud shape_scene(const SurfaceSample& surface, std::size_t inliers,
                              std::size_t outliers, double sigma, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0, 1), cube(-1, 1);
  std::normal_distribution<double> noise(0, sigma);
  PointCloud c;
  for (std::size_t i = 0; i < inliers; ++i) {
    Eigen::Vector3d p, n;
    surface(unit(rng), unit(rng), p, n);
    c.points.push_back((p + noise(rng) * n).cast<float>());
    c.normals.push_back(n.cast<float>());
  }
  for (std::size_t i = 0; i < outliers; ++i) {
    c.points.emplace_back(Eigen::Vector3d(cube(rng), cube(rng), cube(rng)).cast<float>());
    c.normals.push_back(random_unit(rng).cast<float>());
  }
  c.width = static_cast<std::uint32_t>(c.points.size());
  c.height = 1;
  return c;
}

// Unit vectors u, v completing the unit vector a to an orthonormal basis.
inline void basis_of(const Eigen::Vector3d& a, Eigen::Vector3d& u, Eigen::Vector3d& v) {
  u = a.unitOrthogonal();
  v = a.cross(u);
}

// A 1.6 x 1.6 square of the plane n . x + d = 0 centred at -d n.
inline SurfaceSample plane_surface(const Eigen::Vector3d& n, double d) {
  return [n, d](double s, double t, Eigen::Vector3d& p, Eigen::Vector3d& normal) {
    Eigen::Vector3d u, v;
    basis_of(n, u, v);
    p = -d * n + (s - 0.5) * 1.6 * u + (t - 0.5) * 1.6 * v;
    normal = n;
  };
}

inline SurfaceSample sphere_surface(const Eigen::Vector3d& c, double r) {
  return [c, r](double s, double t, Eigen::Vector3d& p, Eigen::Vector3d& normal) {
    const double z = 2 * s - 1, phi = 2 * M_PI * t, q = std::sqrt(1 - z * z);
    normal = Eigen::Vector3d(q * std::cos(phi), q * std::sin(phi), z);
    p = c + r * normal;
  };
}

// A cylinder of radius r around the axis through `point` along unit `axis`, from -0.6 to 0.6.
inline SurfaceSample cylinder_surface(const Eigen::Vector3d& point, const Eigen::Vector3d& axis,
                                      double r) {
  return [point, axis, r](double s, double t, Eigen::Vector3d& p, Eigen::Vector3d& normal) {
    Eigen::Vector3d u, v;
    basis_of(axis, u, v);
    const double phi = 2 * M_PI * t;
    normal = std::cos(phi) * u + std::sin(phi) * v;
    p = point + (s - 0.5) * 1.2 * axis + r * normal;
  };
}

// A cone with `apex`, unit `axis` into it and half-angle `angle` (radians), between 0.2 and 0.9
// metres from the apex along the axis.
inline SurfaceSample cone_surface(const Eigen::Vector3d& apex, const Eigen::Vector3d& axis,
                                  double angle) {
  return [apex, axis, angle](double s, double t, Eigen::Vector3d& p, Eigen::Vector3d& normal) {
    Eigen::Vector3d u, v;
    basis_of(axis, u, v);
    const double phi = 2 * M_PI * t, h = 0.2 + 0.7 * s;
    const Eigen::Vector3d radial = std::cos(phi) * u + std::sin(phi) * v;
    p = apex + h * axis + h * std::tan(angle) * radial;
    normal = std::cos(angle) * radial - std::sin(angle) * axis;
  };
}

// A circle (centre c, radius r, unit plane normal n); noise moves points along the radius.
inline SurfaceSample circle_curve(const Eigen::Vector3d& c, double r, const Eigen::Vector3d& n) {
  return [c, r, n](double, double t, Eigen::Vector3d& p, Eigen::Vector3d& normal) {
    Eigen::Vector3d u, v;
    basis_of(n, u, v);
    const double phi = 2 * M_PI * t;
    normal = std::cos(phi) * u + std::sin(phi) * v;
    p = c + r * normal;
  };
}

// Angle in degrees between two directions, either sign.
inline double axis_angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double c = std::min(1.0, std::abs(a.normalized().dot(b.normalized())));
  return std::acos(c) * 180 / M_PI;
}

}  // namespace cloudforge::test
