// A big mesh's coarse stand-in: vertex clustering with a cell sized for a face count.
#include "cloudforge/viewer/coarse_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "cloudforge/core/error.hpp"
#include "cloudforge/mesh/simplify_clustering.hpp"

namespace cloudforge::viewer {
namespace {

// The layer's vertices and faces as a mesh again (the layer keeps them as a cloud).
TriangleMesh mesh_of(const LoadedLayer& layer) {
  TriangleMesh mesh;
  mesh.vertices = layer.cloud.points;
  mesh.vertex_normals = layer.cloud.normals;
  mesh.vertex_colors = layer.cloud.colors;
  mesh.vertex_extra = layer.cloud.extra;
  mesh.triangles = layer.triangles;
  return mesh;
}

double surface_area(const TriangleMesh& mesh) {
  double area = 0;
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
    const double twice = (b - a).cross(c - a).norm();
    if (std::isfinite(twice)) area += twice / 2;
  }
  return area;
}

}  // namespace

std::size_t coarse_target_faces(std::size_t face_budget) {
  return std::max<std::size_t>(1, std::min(kCoarseTargetFaces, face_budget / 2));
}

std::shared_ptr<const CoarseMesh> build_coarse_mesh(const LoadedLayer& layer,
                                                    std::size_t target_faces) {
  if (!layer.is_mesh || layer.triangles.size() <= target_faces) return nullptr;
  const TriangleMesh mesh = mesh_of(layer);
  const double area = surface_area(mesh);
  if (!(area > 0)) return nullptr;
  // A surface crosses ~1.5 cells per cell face area (mean over orientations) and a clustered
  // surface keeps ~2 faces per cell.
  double cell = std::sqrt(1.5 * area / (static_cast<double>(target_faces) / 2));
  VertexClusteringResult best;
  double best_cell = cell;
  try {
    for (int attempt = 0; attempt < 3; ++attempt) {
      VertexClusteringResult result = simplify_vertex_clustering(mesh, {.voxel_size = cell});
      const double ratio =
          static_cast<double>(result.mesh.triangles.size()) / static_cast<double>(target_faces);
      best = std::move(result);
      best_cell = cell;
      if (ratio > 0.6 && ratio < 1.25) break;
      // Faces scale with 1 / cell^2: correct the cell by the square root of the miss.
      cell *= std::sqrt(std::clamp(ratio, 0.01, 100.0));
    }
  } catch (const InvalidArgument&) {
    return nullptr;  // non-finite vertices: the full mesh is sent alone
  }
  if (best.mesh.triangles.empty() || best.mesh.triangles.size() >= layer.triangles.size()) {
    return nullptr;
  }
  auto coarse = std::make_shared<CoarseMesh>();
  coarse->vertices = best.mesh.vertices.size();
  coarse->triangles = best.mesh.triangles.size();
  coarse->cell_size = best_cell;
  PointCloud cloud = std::move(best.mesh).to_point_cloud();
  // The page decodes both with the layer's layout: every flagged array must be there.
  if (layer.layout.colors && !cloud.has_colors()) cloud.colors.assign(cloud.size(), Rgb8{});
  if (layer.layout.normals && !cloud.has_normals()) {
    cloud.normals.assign(cloud.size(), Eigen::Vector3f::Constant(std::nanf("")));
  }
  std::vector<std::uint32_t> all(cloud.size());
  std::iota(all.begin(), all.end(), 0u);
  coarse->points_blob = encode_points(cloud, all, layer.layout);
  coarse->triangles_blob = encode_triangles(best.mesh.triangles);
  return coarse;
}

}  // namespace cloudforge::viewer
