// View-graph partition: connected components, METIS's recursive bisection of the large ones
// (edge weight = verified inliers), then overlap from each group's strongest outside neighbours.
#include "cloudforge/sfm/image_groups.hpp"

#include <metis.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "cloudforge/core/error.hpp"

namespace cloudforge {
namespace {

using Graph = std::vector<std::map<std::uint32_t, std::size_t>>;  // neighbour -> inliers

std::vector<std::vector<std::uint32_t>> components(const Graph& graph) {
  std::vector<int> seen(graph.size(), 0);
  std::vector<std::vector<std::uint32_t>> out;
  for (std::uint32_t start = 0; start < graph.size(); ++start) {
    if (seen[start]) continue;
    std::vector<std::uint32_t> part{start}, stack{start};
    seen[start] = 1;
    while (!stack.empty()) {
      const std::uint32_t i = stack.back();
      stack.pop_back();
      for (const auto& [j, w] : graph[i]) {
        if (!seen[j]) {
          seen[j] = 1;
          part.push_back(j);
          stack.push_back(j);
        }
      }
    }
    std::sort(part.begin(), part.end());
    out.push_back(std::move(part));
  }
  return out;
}

// METIS on the subgraph of `images` into `parts` parts.
std::vector<std::vector<std::uint32_t>> metis_parts(const Graph& graph,
                                                    const std::vector<std::uint32_t>& images,
                                                    std::size_t parts, std::uint64_t seed) {
  std::map<std::uint32_t, idx_t> local;
  for (std::size_t i = 0; i < images.size(); ++i) local[images[i]] = static_cast<idx_t>(i);
  std::vector<idx_t> xadj{0}, adjncy, adjwgt;
  for (const std::uint32_t i : images) {
    for (const auto& [j, w] : graph[i]) {
      const auto it = local.find(j);
      if (it == local.end()) continue;
      adjncy.push_back(it->second);
      adjwgt.push_back(static_cast<idx_t>(std::min<std::size_t>(w, 1u << 30)));
    }
    xadj.push_back(static_cast<idx_t>(adjncy.size()));
  }
  idx_t n = static_cast<idx_t>(images.size()), ncon = 1, k = static_cast<idx_t>(parts), cut = 0;
  idx_t options[METIS_NOPTIONS];
  METIS_SetDefaultOptions(options);
  options[METIS_OPTION_SEED] = static_cast<idx_t>(seed % 1000003);
  std::vector<idx_t> part(images.size(), 0);
  const int status =
      METIS_PartGraphRecursive(&n, &ncon, xadj.data(), adjncy.data(), nullptr, nullptr,
                               adjwgt.data(), &k, nullptr, nullptr, options, &cut, part.data());
  if (status != METIS_OK) throw Error("METIS could not partition the view graph");
  std::vector<std::vector<std::uint32_t>> out(parts);
  for (std::size_t i = 0; i < images.size(); ++i) {
    out[static_cast<std::size_t>(part[i])].push_back(images[i]);
  }
  std::erase_if(out, [](const auto& g) { return g.empty(); });
  return out;
}

// Splits `images` until every part has at most `max` images.
void split(const Graph& graph, const std::vector<std::uint32_t>& images, std::size_t max,
           std::uint64_t seed, std::vector<std::vector<std::uint32_t>>& out) {
  if (images.size() <= max) {
    out.push_back(images);
    return;
  }
  const std::size_t parts = (images.size() + max - 1) / max;
  for (auto& part : metis_parts(graph, images, std::max<std::size_t>(parts, 2), seed)) {
    if (part.size() == images.size()) {  // METIS kept everything together: halve by index
      const auto half = static_cast<std::ptrdiff_t>(part.size() / 2);
      split(graph, {part.begin(), part.begin() + half}, max, seed, out);
      split(graph, {part.begin() + half, part.end()}, max, seed, out);
    } else {
      split(graph, part, max, seed, out);
    }
  }
}

}  // namespace

std::vector<std::vector<std::uint32_t>> group_images(std::size_t num_images,
                                                     std::span<const SfmVerifiedPair> pairs,
                                                     const ImageGroupingOptions& options) {
  if (options.max_group_images < 3) {
    throw InvalidArgument("max_group_images", "must be at least 3");
  }
  if (!(options.overlap >= 0 && options.overlap <= 1)) {
    throw InvalidArgument("overlap", "must be a fraction in [0, 1]");
  }
  Graph graph(num_images);
  for (const SfmVerifiedPair& p : pairs) {
    if (p.image_a >= num_images || p.image_b >= num_images) {
      throw InvalidArgument("pairs", "an image index is out of range");
    }
    if (p.image_a == p.image_b || p.matches.empty()) continue;
    graph[p.image_a][p.image_b] += p.matches.size();
    graph[p.image_b][p.image_a] += p.matches.size();
  }
  std::vector<std::vector<std::uint32_t>> cores;
  for (const auto& component : components(graph)) {
    split(graph, component, options.max_group_images, options.seed, cores);
  }
  std::vector<std::vector<std::uint32_t>> groups;
  for (const auto& core : cores) {
    std::vector<std::uint32_t> group = core;
    if (core.size() > 1) {
      std::map<std::uint32_t, std::size_t> ties;  // outside image -> inliers with the group
      for (const std::uint32_t i : core) {
        for (const auto& [j, w] : graph[i]) {
          if (!std::binary_search(core.begin(), core.end(), j)) ties[j] += w;
        }
      }
      std::vector<std::pair<std::size_t, std::uint32_t>> ranked;
      for (const auto& [j, w] : ties) ranked.emplace_back(w, j);
      std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) {
        return a.first != b.first ? a.first > b.first : a.second < b.second;
      });
      const auto wanted = std::max<std::size_t>(
          options.min_overlap,
          static_cast<std::size_t>(std::ceil(options.overlap * static_cast<double>(core.size()))));
      for (std::size_t r = 0; r < ranked.size() && r < wanted; ++r)
        group.push_back(ranked[r].second);
      std::sort(group.begin(), group.end());
    }
    groups.push_back(std::move(group));
  }
  std::sort(groups.begin(), groups.end());
  // A small component cut in two can grow back into one group twice: keep it once.
  groups.erase(std::unique(groups.begin(), groups.end()), groups.end());
  return groups;
}

}  // namespace cloudforge
