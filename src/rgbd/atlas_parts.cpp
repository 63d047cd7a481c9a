// Face adjacency, chart borders, shelf packing and seam gains for the texture atlas.
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <numeric>

#include "rgbd/texture_atlas_detail.hpp"

namespace cloudforge::rgbd::detail {
namespace {

struct EdgeFace {
  std::uint32_t lo, hi, face;
  bool operator<(const EdgeFace& o) const {
    return std::tie(lo, hi, face) < std::tie(o.lo, o.hi, o.face);
  }
};

std::vector<EdgeFace> sorted_edges(const TriangleMesh& mesh) {
  std::vector<EdgeFace> edges;
  edges.reserve(3 * mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Triangle& tri = mesh.triangles[t];
    for (std::size_t c = 0; c < 3; ++c) {
      const std::uint32_t a = tri[c], b = tri[(c + 1) % 3];
      if (a == b) continue;
      edges.push_back({std::min(a, b), std::max(a, b), static_cast<std::uint32_t>(t)});
    }
  }
  std::sort(edges.begin(), edges.end());
  return edges;
}

// Calls f(first, last) for each run of entries sharing one edge.
template <typename F>
void for_each_edge(const std::vector<EdgeFace>& edges, F f) {
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    while (j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi) ++j;
    f(i, j);
    i = j;
  }
}

std::uint32_t round_up(std::uint32_t n, bool power_of_two) {
  return power_of_two ? std::bit_ceil(std::max<std::uint32_t>(n, 1))
                      : std::max<std::uint32_t>(n, 1);
}

}  // namespace

FaceAdjacency face_adjacency(const TriangleMesh& mesh) {
  const std::vector<EdgeFace> edges = sorted_edges(mesh);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for_each_edge(edges, [&](std::size_t i, std::size_t j) {
    for (std::size_t a = i; a < j; ++a) {
      for (std::size_t b = i; b < j; ++b) {
        if (edges[a].face != edges[b].face) pairs.emplace_back(edges[a].face, edges[b].face);
      }
    }
  });
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  FaceAdjacency out;
  out.offsets.assign(mesh.triangles.size() + 1, 0);
  for (const auto& p : pairs) ++out.offsets[p.first + 1];
  std::partial_sum(out.offsets.begin(), out.offsets.end(), out.offsets.begin());
  out.faces.reserve(pairs.size());
  for (const auto& p : pairs) out.faces.push_back(p.second);
  return out;
}

std::vector<SeamEdge> chart_borders(const TriangleMesh& mesh,
                                    std::span<const std::uint32_t> chart) {
  const std::vector<EdgeFace> edges = sorted_edges(mesh);
  std::vector<SeamEdge> out;
  for_each_edge(edges, [&](std::size_t i, std::size_t j) {
    for (std::size_t a = i; a < j; ++a) {
      for (std::size_t b = a + 1; b < j; ++b) {
        if (chart[edges[a].face] == chart[edges[b].face]) continue;
        out.push_back({edges[a].lo, edges[a].hi, std::min(edges[a].face, edges[b].face),
                       std::max(edges[a].face, edges[b].face)});
      }
    }
  });
  return out;
}

Eigen::Vector2i pack_shelves(std::vector<PackedRect>& rects, bool power_of_two) {
  std::vector<std::size_t> order(rects.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (rects[a].height != rects[b].height) return rects[a].height > rects[b].height;
    return rects[a].width > rects[b].width;
  });
  double area = 0;
  std::uint32_t widest = 1;
  for (const PackedRect& r : rects) {
    area += static_cast<double>(r.width) * r.height;
    widest = std::max(widest, r.width);
  }
  const std::uint32_t width = round_up(
      std::max(widest, static_cast<std::uint32_t>(std::ceil(std::sqrt(1.1 * area)))), power_of_two);
  std::uint32_t x = 0, y = 0, shelf = 0;
  for (std::size_t i : order) {
    PackedRect& r = rects[i];
    if (x + r.width > width) y += shelf, x = 0, shelf = 0;
    r.x = x, r.y = y;
    x += r.width;
    shelf = std::max(shelf, r.height);
  }
  return {static_cast<int>(width), static_cast<int>(round_up(y + shelf, power_of_two))};
}

std::vector<Eigen::Vector3f> solve_seam_gains(std::size_t charts,
                                              std::span<const SeamSample> samples,
                                              double regularization) {
  std::vector<Eigen::Vector3f> gains(charts, Eigen::Vector3f::Ones());
  if (samples.empty() || charts == 0) return gains;
  for (int channel = 0; channel < 3; ++channel) {
    std::vector<double> own(charts, 0.0);
    std::vector<Eigen::Triplet<double>> entries;
    entries.reserve(4 * samples.size() + charts);
    for (const SeamSample& s : samples) {
      const double ci = s.colour_i[channel] + 1.0,
                   cj = s.colour_j[channel] + 1.0;  // +1: no zero rows
      entries.emplace_back(s.chart_i, s.chart_i, ci * ci);
      entries.emplace_back(s.chart_j, s.chart_j, cj * cj);
      entries.emplace_back(s.chart_i, s.chart_j, -ci * cj);
      entries.emplace_back(s.chart_j, s.chart_i, -ci * cj);
      own[s.chart_i] += ci * ci, own[s.chart_j] += cj * cj;
    }
    Eigen::VectorXd rhs(static_cast<Eigen::Index>(charts));
    for (std::size_t c = 0; c < charts; ++c) {
      // A floor keeps the system definite with regularization 0 and for charts on no seam.
      const double pull = std::max(regularization * own[c], 1e-9 * own[c] + 1e-12);
      entries.emplace_back(c, c, pull);
      rhs[static_cast<Eigen::Index>(c)] = pull;
    }
    Eigen::SparseMatrix<double> a(static_cast<Eigen::Index>(charts),
                                  static_cast<Eigen::Index>(charts));
    a.setFromTriplets(entries.begin(), entries.end());
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(a);
    if (solver.info() != Eigen::Success) continue;
    const Eigen::VectorXd g = solver.solve(rhs);
    for (std::size_t c = 0; c < charts; ++c) {
      const double value = g[static_cast<Eigen::Index>(c)];
      gains[c][channel] =
          std::isfinite(value) ? static_cast<float>(std::clamp(value, 0.2, 5.0)) : 1.0f;
    }
  }
  return gains;
}

}  // namespace cloudforge::rgbd::detail
