#include "cloudforge/core/triangle_mesh.hpp"

#include <cstring>
#include <limits>
#include <string>
#include <utility>

#include "cloudforge/core/error.hpp"

namespace cloudforge {

void TriangleMesh::validate() const {
  const std::size_t n = vertices.size();
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    for (std::uint32_t v : triangles[t]) {
      if (v >= n) {
        throw InvalidArgument("triangles", "triangle " + std::to_string(t) + " uses vertex " +
                                               std::to_string(v) + " but the mesh has " +
                                               std::to_string(n) + " vertices");
      }
    }
  }
  if (!vertex_normals.empty() && vertex_normals.size() != n) {
    throw InvalidArgument("vertex_normals", "size differs from the vertex count");
  }
  if (!vertex_colors.empty() && vertex_colors.size() != n) {
    throw InvalidArgument("vertex_colors", "size differs from the vertex count");
  }
  if (!triangle_uvs.empty() && triangle_uvs.size() != 3 * triangles.size()) {
    throw InvalidArgument("triangle_uvs", "must hold 3 entries per triangle");
  }
}

PointCloud TriangleMesh::to_point_cloud() const& {
  PointCloud cloud;
  cloud.points = vertices;
  cloud.normals = vertex_normals;
  cloud.colors = vertex_colors;
  cloud.extra = vertex_extra;
  cloud.set_unorganized();
  return cloud;
}

PointCloud TriangleMesh::to_point_cloud() && {
  PointCloud cloud;
  cloud.points = std::move(vertices);
  cloud.normals = std::move(vertex_normals);
  cloud.colors = std::move(vertex_colors);
  cloud.extra = std::move(vertex_extra);
  vertices.clear();  // a moved-from vector is only "valid but unspecified"
  vertex_normals.clear();
  vertex_colors.clear();
  cloud.set_unorganized();
  return cloud;
}

bool TriangleMesh::identical_to(const TriangleMesh& o) const {
  auto same = [](const auto& a, const auto& b) {
    using T = typename std::decay_t<decltype(a)>::value_type;
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
  };
  return same(vertices, o.vertices) && triangles == o.triangles &&
         same(vertex_normals, o.vertex_normals) && vertex_colors == o.vertex_colors &&
         same(triangle_uvs, o.triangle_uvs) && vertex_extra == o.vertex_extra;
}

std::vector<Eigen::Vector3f> estimate_vertex_normals(const TriangleMesh& mesh) {
  std::vector<Eigen::Vector3d> sum(mesh.vertices.size(), Eigen::Vector3d::Zero());
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
    const Eigen::Vector3d area_normal = (b - a).cross(c - a);  // length = 2 * area
    for (std::uint32_t v : t) sum[v] += area_normal;
  }
  std::vector<Eigen::Vector3f> normals(sum.size());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < sum.size(); ++i) {
    const double len = sum[i].norm();
    normals[i] =
        len > 0 ? Eigen::Vector3f((sum[i] / len).cast<float>()) : Eigen::Vector3f::Constant(nan);
  }
  return normals;
}

std::vector<std::uint32_t> drop_unused_vertices(TriangleMesh& mesh) {
  constexpr std::uint32_t kDropped = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> index(mesh.vertices.size(), kDropped);
  for (const Triangle& f : mesh.triangles) {
    for (std::uint32_t v : f) index[v] = 0;
  }
  std::vector<std::size_t> kept;
  kept.reserve(index.size());
  for (std::size_t i = 0; i < index.size(); ++i) {
    if (index[i] == kDropped) continue;
    index[i] = static_cast<std::uint32_t>(kept.size());
    kept.push_back(i);
  }
  if (kept.size() == index.size()) return index;  // nothing unused: index is the identity
  const auto compact = [&](auto& values) {
    if (values.empty()) return;
    for (std::size_t k = 0; k < kept.size(); ++k) values[k] = values[kept[k]];
    values.resize(kept.size());
  };
  compact(mesh.vertices);
  compact(mesh.vertex_normals);
  compact(mesh.vertex_colors);
  mesh.vertex_extra.select(kept);
  for (Triangle& f : mesh.triangles) {
    for (std::uint32_t& v : f) v = index[v];
  }
  return index;
}

}  // namespace cloudforge
