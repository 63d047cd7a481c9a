#include "cloudforge/synth/mesh_sampling.hpp"

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "synth/counter_random.hpp"

namespace cloudforge {

PointCloud sample_mesh_surface(const TriangleMesh& mesh, std::size_t count, std::uint64_t seed) {
  mesh.validate();
  // Running area sums in triangle order: the same doubles on every run.
  std::vector<double> cumulative(mesh.triangles.size());
  double total = 0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Triangle& f = mesh.triangles[t];
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>();
    const double area = 0.5 * (mesh.vertices[f[1]].cast<double>() - a)
                                  .cross(mesh.vertices[f[2]].cast<double>() - a)
                                  .norm();
    if (std::isfinite(area)) total += area;  // NaN corners: never picked
    cumulative[t] = total;
  }
  PointCloud cloud;
  if (count == 0) return cloud;
  if (!(total > 0)) throw InvalidArgument("mesh", "has no surface area to sample");
  cloud.points.resize(count);
  cloud.normals.resize(count);
  Attribute& triangle = cloud.extra.add("triangle", ScalarType::Int32, 1, count);
  const std::span<std::int32_t> triangle_ids = triangle.as<std::int32_t>();
  parallel_for(count, 1024, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const std::uint64_t b0 = synth::detail::counter_bits(seed, i);
      const std::uint64_t b1 = synth::detail::mix(b0), b2 = synth::detail::mix(b1);
      // The first triangle whose running sum exceeds the draw: zero-area ones are skipped.
      const double pick = synth::detail::unit_uniform(b0) * total;
      auto it = std::upper_bound(cumulative.begin(), cumulative.end(), pick);
      // A draw that rounds up to the total takes the last triangle with an area.
      if (it == cumulative.end())
        it = std::lower_bound(cumulative.begin(), cumulative.end(), total);
      const std::size_t t = static_cast<std::size_t>(it - cumulative.begin());
      const Triangle& f = mesh.triangles[t];
      const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>();
      const Eigen::Vector3d b = mesh.vertices[f[1]].cast<double>();
      const Eigen::Vector3d c = mesh.vertices[f[2]].cast<double>();
      // Uniform in the triangle: sqrt of one draw for the distance from corner a.
      const double r1 = std::sqrt(synth::detail::unit_uniform(b1));
      const double r2 = synth::detail::unit_uniform(b2);
      const Eigen::Vector3d p = (1 - r1) * a + r1 * (1 - r2) * b + r1 * r2 * c;
      cloud.points[i] = p.cast<float>();
      cloud.normals[i] = (b - a).cross(c - a).normalized().cast<float>();
      triangle_ids[i] = static_cast<std::int32_t>(t);
    }
  });
  cloud.set_unorganized();
  return cloud;
}

}  // namespace cloudforge
