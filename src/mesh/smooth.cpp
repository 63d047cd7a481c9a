#include "cloudforge/mesh/smooth.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "mesh/mesh_common.hpp"

namespace cloudforge {
namespace {

// Each vertex's distinct edge neighbours (compressed rows) and whether it lies on a border.
struct Neighbours {
  std::vector<std::uint32_t> offsets, list;
  std::vector<std::uint8_t> boundary;
};

Neighbours neighbours_of(const TriangleMesh& mesh) {
  std::vector<std::uint64_t> edges;
  edges.reserve(3 * mesh.triangles.size());
  for (const Triangle& t : mesh.triangles) {
    for (int c = 0; c < 3; ++c) {
      if (t[c] != t[(c + 1) % 3]) edges.push_back(mesh::detail::edge_key(t[c], t[(c + 1) % 3]));
    }
  }
  std::sort(edges.begin(), edges.end());
  Neighbours n;
  const std::size_t count = mesh.vertices.size();
  n.offsets.assign(count + 1, 0);
  n.boundary.assign(count, 0);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    const auto u = static_cast<std::uint32_t>(edges[i] >> 32);
    const auto v = static_cast<std::uint32_t>(edges[i] & 0xffffffffu);
    if (j - i == 1) n.boundary[u] = n.boundary[v] = 1;
    pairs.emplace_back(u, v);
    pairs.emplace_back(v, u);
    i = j;
  }
  std::sort(pairs.begin(), pairs.end());
  for (const auto& [u, v] : pairs) ++n.offsets[u + 1];
  for (std::size_t v = 0; v < count; ++v) n.offsets[v + 1] += n.offsets[v];
  n.list.reserve(pairs.size());
  for (const auto& [u, v] : pairs) n.list.push_back(v);
  return n;
}

}  // namespace

TriangleMesh smooth_taubin(const TriangleMesh& mesh, const TaubinOptions& options) {
  if (!(options.lambda > 0 && options.lambda <= 1)) {
    throw InvalidArgument("lambda", "must be in (0, 1]");
  }
  if (!(options.mu >= -1 && options.mu <= 0)) throw InvalidArgument("mu", "must be in [-1, 0]");
  mesh::detail::check_mesh(mesh, "mesh", false);
  const Neighbours n = neighbours_of(mesh);
  const std::size_t count = mesh.vertices.size();
  std::vector<Eigen::Vector3d> x(count), next(count);
  for (std::size_t v = 0; v < count; ++v) x[v] = mesh.vertices[v].cast<double>();
  const auto step = [&](double factor) {
    parallel_for(count, 1024, [&](std::size_t begin, std::size_t end) {
      for (std::size_t v = begin; v < end; ++v) {
        const std::uint32_t lo = n.offsets[v], hi = n.offsets[v + 1];
        if (lo == hi || (options.pin_boundary && n.boundary[v])) {
          next[v] = x[v];
          continue;
        }
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (std::uint32_t k = lo; k < hi; ++k) mean += x[n.list[k]];
        mean /= double(hi - lo);
        next[v] = x[v] + factor * (mean - x[v]);
      }
    });
    std::swap(x, next);
  };
  for (std::size_t i = 0; i < options.iterations; ++i) {
    step(options.lambda);
    if (options.mu != 0) step(options.mu);
  }
  TriangleMesh out = mesh;
  for (std::size_t v = 0; v < count; ++v) out.vertices[v] = x[v].cast<float>();
  if (!out.vertex_normals.empty()) out.vertex_normals = estimate_vertex_normals(out);
  return out;
}

TriangleMesh smooth_laplacian(const TriangleMesh& mesh, double lambda, std::size_t iterations,
                              bool pin_boundary) {
  return smooth_taubin(
      mesh, {.lambda = lambda, .mu = 0, .iterations = iterations, .pin_boundary = pin_boundary});
}

}  // namespace cloudforge
