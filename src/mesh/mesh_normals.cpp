#include "cloudforge/mesh/mesh_normals.hpp"

#include <limits>

#include "mesh/mesh_common.hpp"

namespace cloudforge {

std::vector<Eigen::Vector3f> estimate_face_normals(const TriangleMesh& mesh) {
  mesh.validate();
  std::vector<Eigen::Vector3f> normals(mesh.triangles.size());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t f = 0; f < normals.size(); ++f) {
    const Triangle& t = mesh.triangles[f];
    const Eigen::Vector3d n = mesh::detail::area_normal(mesh.vertices[t[0]].cast<double>(),
                                                        mesh.vertices[t[1]].cast<double>(),
                                                        mesh.vertices[t[2]].cast<double>());
    const double len = n.norm();
    normals[f] =
        len > 0 ? Eigen::Vector3f((n / len).cast<float>()) : Eigen::Vector3f::Constant(nan);
  }
  return normals;
}

std::vector<double> face_areas(const TriangleMesh& mesh) {
  mesh.validate();
  std::vector<double> areas(mesh.triangles.size());
  for (std::size_t f = 0; f < areas.size(); ++f) {
    const Triangle& t = mesh.triangles[f];
    areas[f] = 0.5 * mesh::detail::area_normal(mesh.vertices[t[0]].cast<double>(),
                                               mesh.vertices[t[1]].cast<double>(),
                                               mesh.vertices[t[2]].cast<double>())
                         .norm();
  }
  return areas;
}

const std::vector<Eigen::Vector3f>& add_vertex_normals(TriangleMesh& mesh) {
  mesh.validate();
  mesh.vertex_normals = estimate_vertex_normals(mesh);
  return mesh.vertex_normals;
}

}  // namespace cloudforge
