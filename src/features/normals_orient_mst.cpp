// Consistent normal orientation along a minimum spanning tree of the kNN graph (Kruskal), with
// memory O(n * k): one 12-byte edge per (point, neighbour) slot, then a tree of n - 1 edges.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <numeric>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/features/normals.hpp"
#include "features/feature_common.hpp"

namespace cloudforge {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

struct Edge {
  float weight;
  std::uint32_t a, b;  // a < b
};

bool edge_less(const Edge& x, const Edge& y) {
  if (x.weight != y.weight) return x.weight < y.weight;
  if (x.a != y.a) return x.a < y.a;
  return x.b < y.b;
}

std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];  // path halving
    x = parent[x];
  }
  return x;
}

// Sorts in parallel: fixed-size chunks sorted independently, then merged pairwise. The result is
// the unique order of edge_less (a total order), so it is the same whatever the thread count.
void sort_edges(std::vector<Edge>& edges) {
  constexpr std::size_t kChunk = 1 << 20;
  const std::size_t n = edges.size();
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  parallel_for(chunks, 1, [&](std::size_t b, std::size_t e) {
    for (std::size_t c = b; c < e; ++c) {
      std::sort(edges.begin() + static_cast<std::ptrdiff_t>(c * kChunk),
                edges.begin() + static_cast<std::ptrdiff_t>(std::min(n, (c + 1) * kChunk)),
                edge_less);
    }
  });
  for (std::size_t width = kChunk; width < n; width *= 2) {
    const std::size_t pairs = (n + 2 * width - 1) / (2 * width);
    parallel_for(pairs, 1, [&](std::size_t b, std::size_t e) {
      for (std::size_t p = b; p < e; ++p) {
        const std::size_t lo = p * 2 * width, mid = std::min(n, lo + width),
                          hi = std::min(n, lo + 2 * width);
        if (mid < hi) {
          std::inplace_merge(edges.begin() + static_cast<std::ptrdiff_t>(lo),
                             edges.begin() + static_cast<std::ptrdiff_t>(mid),
                             edges.begin() + static_cast<std::ptrdiff_t>(hi), edge_less);
        }
      }
    });
  }
}

}  // namespace

void orient_normals_mst(std::span<const Eigen::Vector3f> points, std::span<Eigen::Vector3f> normals,
                        std::size_t k, const Progress& progress) {
  if (k < 1) throw InvalidArgument("mst_k", "must be at least 1");
  if (points.size() != normals.size()) throw InvalidArgument("normals", "must match the points");
  const std::size_t n = points.size();
  if (n >= kNone) throw InvalidArgument("points", "at most 2^32 - 2 points");
  if (n == 0) return;
  auto valid = [&](std::size_t i) { return is_finite(points[i]) && normals[i].allFinite(); };

  // 1. Edges of the kNN graph (slot i * k + j for the j-th neighbour of i other than itself).
  std::vector<Edge> edges(n * k, Edge{0, kNone, kNone});
  {
    features::detail::for_each_neighborhood_blocked(
        points, Neighborhood::knn(k + 1), progress, 0.0, 0.5, 1 << 15,
        [&](std::size_t i, std::span<const Neighbor> hood) {
          if (!valid(i)) return;
          std::size_t slot = i * k;
          for (const Neighbor& nb : hood) {
            if (nb.index == i || !valid(nb.index) || slot == (i + 1) * k) continue;
            const float w = 1.0f - std::abs(normals[i].dot(normals[nb.index]));
            const auto ii = static_cast<std::uint32_t>(i);
            edges[slot++] = Edge{std::max(w, 0.0f), std::min(ii, nb.index), std::max(ii, nb.index)};
          }
        });
  }
  edges.erase(
      std::remove_if(edges.begin(), edges.end(), [](const Edge& e) { return e.a == kNone; }),
      edges.end());
  progress.check_cancelled();
  sort_edges(edges);
  progress.update(0.7, "orienting normals");

  // 2. Kruskal: the tree's edges, in CSR form.
  std::vector<std::uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  std::vector<std::uint32_t> degree(n + 1, 0);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> tree_edges;
  tree_edges.reserve(n);
  for (const Edge& e : edges) {
    const std::uint32_t ra = find_root(parent, e.a), rb = find_root(parent, e.b);
    if (ra == rb) continue;
    parent[std::max(ra, rb)] = std::min(ra, rb);  // lower root wins: deterministic
    tree_edges.emplace_back(e.a, e.b);
    ++degree[e.a];
    ++degree[e.b];
  }
  std::vector<Edge>().swap(edges);
  std::vector<std::uint32_t> offsets(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) offsets[i + 1] = offsets[i] + degree[i];
  std::vector<std::uint32_t> adjacency(offsets[n]);
  std::fill(degree.begin(), degree.end(), 0u);
  for (const auto& [a, b] : tree_edges) {
    adjacency[offsets[a] + degree[a]++] = b;
    adjacency[offsets[b] + degree[b]++] = a;
  }
  std::vector<std::pair<std::uint32_t, std::uint32_t>>().swap(tree_edges);
  progress.update(0.85, "orienting normals");

  // 3. One seed per component (its highest point), then a walk flipping children to agree.
  std::vector<std::uint32_t>& seed = degree;  // reused: seed of each root
  std::fill(seed.begin(), seed.end(), kNone);
  for (std::size_t i = 0; i < n; ++i) {
    if (!valid(i)) continue;
    const std::uint32_t r = find_root(parent, static_cast<std::uint32_t>(i));
    if (seed[r] == kNone || points[i].z() > points[seed[r]].z())
      seed[r] = static_cast<std::uint32_t>(i);
  }
  std::vector<std::uint32_t>& queue = parent;  // reused: roots are no longer needed after seeding
  std::vector<bool> visited(n, false);
  std::vector<std::uint32_t> seeds;
  for (std::size_t r = 0; r < n; ++r) {
    if (seed[r] != kNone) seeds.push_back(seed[r]);
  }
  std::size_t head = 0, tail = 0;
  for (const std::uint32_t s : seeds) {
    if (normals[s].z() < 0) normals[s] = -normals[s];
    visited[s] = true;
    queue[tail++] = s;
    while (head < tail) {
      const std::uint32_t u = queue[head++];
      for (std::uint32_t a = offsets[u]; a < offsets[u + 1]; ++a) {
        const std::uint32_t v = adjacency[a];
        if (visited[v]) continue;
        visited[v] = true;
        if (normals[u].dot(normals[v]) < 0) normals[v] = -normals[v];
        queue[tail++] = v;
      }
    }
  }
  progress.update(1.0, "orienting normals");
}

}  // namespace cloudforge
