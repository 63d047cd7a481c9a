#include "cloudforge/mesh/color_transfer.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/search/kdtree.hpp"

namespace cloudforge {

ColorTransferResult transfer_vertex_colors(TriangleMesh& mesh, const PointCloud& cloud,
                                           const ColorTransferOptions& o) {
  if (o.k == 0) throw InvalidArgument("k", "must be >= 1");
  if (!(o.max_distance >= 0) || !std::isfinite(o.max_distance)) {
    throw InvalidArgument("max_distance", "must be finite and >= 0");
  }
  if (!cloud.has_colors()) throw InvalidArgument("cloud", "has no colours to transfer");
  const KdTree tree(cloud.points);
  if (tree.size() == 0) throw InvalidArgument("cloud", "has no finite point");
  const std::size_t n = mesh.vertices.size();
  const NeighborLists hoods = tree.search_all(mesh.vertices, Neighborhood::knn(o.k));

  std::vector<float> nearest;
  for (std::size_t v = 0; v < n; ++v) {
    if (!hoods.of(v).empty()) nearest.push_back(std::sqrt(hoods.of(v)[0].squared_distance));
  }
  double softening = 1e-6;
  if (!nearest.empty()) {
    std::nth_element(nearest.begin(), nearest.begin() + nearest.size() / 2, nearest.end());
    softening = std::max(softening, 0.1 * nearest[nearest.size() / 2]);
  }

  mesh.vertex_colors.assign(n, o.fallback);
  std::vector<std::uint8_t> far(n, 0);
  parallel_for(n, 1024, [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = begin; v < end; ++v) {
      const auto hood = hoods.of(v);
      if (hood.empty() ||
          (o.max_distance > 0 && std::sqrt(hood[0].squared_distance) > o.max_distance)) {
        far[v] = 1;
        continue;
      }
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      double total = 0;
      for (const Neighbor& nb : hood) {
        const double w = 1.0 / (std::sqrt(nb.squared_distance) + softening);
        const Rgb8& c = cloud.colors[nb.index];
        sum += w * Eigen::Vector3d(c.r, c.g, c.b);
        total += w;
      }
      const Eigen::Vector3d c = (sum / total).array().round().min(255.0).max(0.0);
      mesh.vertex_colors[v] = {static_cast<std::uint8_t>(c.x()), static_cast<std::uint8_t>(c.y()),
                               static_cast<std::uint8_t>(c.z())};
    }
  });
  ColorTransferResult r;
  r.too_far = static_cast<std::size_t>(std::count(far.begin(), far.end(), 1));
  r.colored = n - r.too_far;
  return r;
}

}  // namespace cloudforge
