#include "support/shapes.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "support/test_support.hpp"

namespace cloudforge::test {

PointCloud noisy_sphere(std::size_t n, float sigma, std::uint32_t seed, Eigen::Vector3f centre) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0, 1);
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3f d(g(rng), g(rng), g(rng));
    d.normalize();
    c.points.push_back(centre + d * (1.0f + sigma * g(rng)));
  }
  c.set_unorganized();
  return c;
}

PointCloud sphere_with_normals(std::size_t n, float radius, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0, 1);
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3f d(g(rng), g(rng), g(rng));
    d.normalize();
    c.points.push_back(radius * d);
    c.normals.push_back(d);  // outward
  }
  c.set_unorganized();
  return c;
}

PointCloud bumpy_sphere(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0, 1);
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3f d(g(rng), g(rng), g(rng));
    d.normalize();
    c.points.push_back(d * (1.0f + 0.3f * d.x() * d.y()));
  }
  c.set_unorganized();
  return c;
}

PointCloud planted_cloud(std::size_t n, std::uint32_t seed, std::vector<std::size_t>* planted) {
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  PointCloud cloud = random_cloud(n, seed);
  std::mt19937 rng(seed + 1);
  std::normal_distribution<float> g(0.0f, 1.0f);
  std::uniform_real_distribution<float> far(3.0f, 6.0f);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f dir = Eigen::Vector3f(g(rng), g(rng), g(rng)).normalized();
    cloud.points[i] = dir * (1.0f + 0.02f * g(rng));
  }
  for (std::size_t i = 7; i < n; i += 97) {  // far away, alone
    cloud.points[i] = Eigen::Vector3f(g(rng), g(rng), g(rng)).normalized() * far(rng);
  }
  for (std::size_t i = 11; i < n; i += 131) cloud.points[i] = Eigen::Vector3f::Constant(kNaN);
  for (std::size_t i = 13; i + 1 < n; i += 151) cloud.points[i + 1] = cloud.points[i];
  for (std::size_t i = 0; planted && i < n; ++i) {
    if (cloud.points[i].norm() > 2.5f) planted->push_back(i);
  }
  return cloud;
}

PointCloud random_cloud_with_nans(std::size_t n, std::uint32_t seed, int axis, std::size_t first,
                                  std::size_t every) {
  PointCloud c = random_cloud(n, seed);
  for (std::size_t i = first; i < n; i += every) c.points[i][axis] = std::nanf("");
  return c;
}

PointCloud cylinder(int around, int along, float radius, float step) {
  PointCloud c;
  for (int i = 0; i < around; ++i) {
    for (int j = 0; j < along; ++j) {
      const float a =
          2 * std::numbers::pi_v<float> * static_cast<float>(i) / static_cast<float>(around);
      c.points.emplace_back(radius * std::cos(a), radius * std::sin(a),
                            step * static_cast<float>(j));
    }
  }
  c.set_unorganized();
  return c;
}

PointCloud plane_grid(const Eigen::Vector3f& origin, const Eigen::Vector3f& u,
                      const Eigen::Vector3f& v, int nu, int nv, float du, float dv,
                      std::optional<Eigen::Vector3f> normal) {
  PointCloud c;
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      c.points.push_back(origin + du * static_cast<float>(i) * u + dv * static_cast<float>(j) * v);
      if (normal) c.normals.push_back(*normal);
    }
  }
  c.set_unorganized();
  return c;
}

TriangleMesh unit_square_mesh() {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

std::vector<Eigen::Vector3f> uniform_points(std::size_t n, std::uint32_t seed, float extent,
                                            float offset, std::size_t nan_every) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-extent, extent);
  std::vector<Eigen::Vector3f> pts(n);
  for (std::size_t i = 0; i < n; ++i) {
    pts[i] = Eigen::Vector3f(u(rng), u(rng), u(rng)) + Eigen::Vector3f::Constant(offset);
    if (nan_every > 0 && i % nan_every == 5) pts[i].y() = std::nanf("");
  }
  return pts;
}

std::vector<Eigen::Vector3f> random_points(std::size_t n, std::uint32_t seed, bool on_grid) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::uniform_int_distribution<int> gi(-4, 4);
  auto g = [&] { return static_cast<float>(gi(rng)); };
  std::vector<Eigen::Vector3f> pts(n);
  for (auto& p : pts) {
    // Grid points create many exactly tied distances.
    p = on_grid ? Eigen::Vector3f(g(), g(), g()) * 0.25f : Eigen::Vector3f(u(rng), u(rng), u(rng));
  }
  return pts;
}

}  // namespace cloudforge::test
