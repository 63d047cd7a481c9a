#include "cloudforge/mesh/trim_to_points.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/search/kdtree.hpp"
#include "mesh/mesh_common.hpp"

namespace cloudforge {

TrimToPointsResult trim_to_points(const TriangleMesh& mesh, const PointCloud& cloud,
                                  const TrimToPointsOptions& options) {
  const double max_distance = options.max_distance;
  const int min_near_corners = options.min_near_corners;
  if (!(max_distance > 0) || !std::isfinite(max_distance)) {
    throw InvalidArgument("max_distance", "must be finite and > 0");
  }
  if (min_near_corners < 1 || min_near_corners > 3) {
    throw InvalidArgument("min_near_corners", "must be 1, 2 or 3");
  }
  mesh::detail::check_mesh(mesh, "mesh", false);
  const KdTree tree(cloud.points);
  if (tree.size() == 0) throw InvalidArgument("cloud", "has no finite point");

  const float limit2 = static_cast<float>(max_distance * max_distance);
  std::vector<std::uint8_t> near(mesh.vertices.size(), 0);
  parallel_for(mesh.vertices.size(), 1024, [&](std::size_t begin, std::size_t end) {
    std::vector<Neighbor> nb;
    for (std::size_t v = begin; v < end; ++v) {
      tree.knn(mesh.vertices[v], 1, nb);
      near[v] = !nb.empty() && nb[0].squared_distance <= limit2;
    }
  });
  std::vector<Triangle> kept;
  std::vector<std::uint32_t> source;
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const Triangle& t = mesh.triangles[f];
    if (near[t[0]] + near[t[1]] + near[t[2]] >= min_near_corners) {
      kept.push_back(t);
      source.push_back(static_cast<std::uint32_t>(f));
    }
  }
  TrimToPointsResult r;
  r.removed_faces = mesh.triangles.size() - kept.size();
  r.mesh = mesh::detail::keep_faces(mesh, kept, source);
  return r;
}

}  // namespace cloudforge
