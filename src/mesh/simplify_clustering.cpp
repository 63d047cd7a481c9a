#include "cloudforge/mesh/simplify_clustering.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "cloudforge/core/error.hpp"
#include "cloudforge/search/voxel_hash.hpp"
#include "mesh/mesh_common.hpp"
#include "mesh/quadric.hpp"

namespace cloudforge {

VertexClusteringResult simplify_vertex_clustering(const TriangleMesh& mesh,
                                                  const VertexClusteringOptions& options) {
  if (!(options.voxel_size > 0 && std::isfinite(options.voxel_size))) {
    throw InvalidArgument("voxel_size", "must be finite and > 0");
  }
  mesh::detail::check_mesh(mesh, "mesh", true);
  const float size = static_cast<float>(options.voxel_size);
  const VoxelHashGrid grid(mesh.vertices, {.voxel_size = size, .origin = Eigen::Vector3f::Zero()});
  const std::size_t clusters = grid.voxel_count();
  std::vector<std::uint32_t> cluster(mesh.vertices.size());
  std::vector<VoxelKey> keys(clusters);
  std::size_t c = 0;
  grid.for_each_voxel([&](const VoxelKey& key, std::span<const std::uint32_t> members) {
    keys[c] = key;
    for (std::uint32_t v : members) cluster[v] = static_cast<std::uint32_t>(c);
    ++c;
  });
  // Quadrics in coordinates about the mesh's centre, so large offsets cost no precision.
  Eigen::AlignedBox3d box;
  for (const auto& v : mesh.vertices) box.extend(v.cast<double>());
  const Eigen::Vector3d centre = box.center();
  std::vector<mesh::detail::Quadric> quadric(clusters);
  std::vector<Eigen::Vector3d> mean(clusters, Eigen::Vector3d::Zero());
  std::vector<double> members(clusters, 0);
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    mean[cluster[v]] += mesh.vertices[v].cast<double>() - centre;
    members[cluster[v]] += 1;
  }
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>() - centre;
    const Eigen::Vector3d n =
        mesh::detail::area_normal(a, mesh.vertices[t[1]].cast<double>() - centre,
                                  mesh.vertices[t[2]].cast<double>() - centre);
    const double len = n.norm();
    if (!(len > 0)) continue;
    const auto q = mesh::detail::Quadric::plane(n / len, -(n / len).dot(a), len / 2);
    for (std::uint32_t v : t) quadric[cluster[v]] += q;
  }
  TriangleMesh reps;
  reps.vertices.resize(clusters);
  for (std::size_t k = 0; k < clusters; ++k) {
    const Eigen::Vector3d centroid = mean[k] / members[k];
    Eigen::Vector3d p = centroid;
    const Eigen::Vector3d lo =
        Eigen::Vector3d(double(keys[k].x), double(keys[k].y), double(keys[k].z)) * double(size) -
        centre;
    const Eigen::Vector3d hi = lo + Eigen::Vector3d::Constant(double(size));
    // The minimiser nearest the centroid (on a crease where the cell holds two planes, on the
    // plane where it holds one), only when it lies in the cell: outside, it is an artefact of
    // nearly parallel planes and would pull the vertex away.
    const Eigen::Vector3d x = quadric[k].minimizer_near(centroid, 1e-3);
    if ((x.array() >= lo.array()).all() && (x.array() <= hi.array()).all()) p = x;
    reps.vertices[k] = (p + centre).cast<float>();
  }
  mesh::detail::average_vertex_attributes(mesh, cluster, clusters, reps);
  VertexClusteringResult result;
  result.clusters = clusters;
  std::vector<std::pair<Triangle, std::uint32_t>> sorted;
  std::vector<Triangle> faces;
  for (const Triangle& t : mesh.triangles) {
    const Triangle m = {cluster[t[0]], cluster[t[1]], cluster[t[2]]};
    if (m[0] == m[1] || m[1] == m[2] || m[0] == m[2]) continue;
    Triangle key = m;
    std::sort(key.begin(), key.end());
    sorted.emplace_back(key, static_cast<std::uint32_t>(faces.size()));
    faces.push_back(m);
  }
  std::sort(sorted.begin(), sorted.end());
  std::vector<std::uint8_t> drop(faces.size(), 0);
  for (std::size_t i = 1; i < sorted.size(); ++i) {
    if (sorted[i].first == sorted[i - 1].first) drop[sorted[i].second] = 1;
  }
  std::vector<Triangle> kept;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    if (!drop[i]) kept.push_back(faces[i]);
  }
  result.faces_removed = mesh.triangles.size() - kept.size();
  result.mesh = mesh::detail::keep_faces(reps, kept);
  return result;
}

}  // namespace cloudforge
