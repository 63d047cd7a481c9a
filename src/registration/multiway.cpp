#include "cloudforge/registration/multiway.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/transform.hpp"

namespace cloudforge {
namespace {

void check_options(std::span<const PointCloud> scans, const MultiwayOptions& o) {
  if (scans.size() < 2) {
    throw InvalidArgument("scans", "needs at least 2 scans, has " + std::to_string(scans.size()));
  }
  if (!o.initial_poses.empty() && o.initial_poses.size() != scans.size()) {
    throw InvalidArgument("initial_poses", "has " + std::to_string(o.initial_poses.size()) +
                                               " poses for " + std::to_string(scans.size()) +
                                               " scans");
  }
  for (std::size_t i = 0; i < o.initial_poses.size(); ++i) {
    if (auto why = not_rigid(o.initial_poses[i].matrix())) {
      throw InvalidArgument("initial_poses[" + std::to_string(i) + "]", "is not rigid: " + *why);
    }
  }
  if (!(o.min_box_overlap >= 0 && o.min_box_overlap <= 1)) {
    throw InvalidArgument("min_box_overlap", "must be in [0, 1]");
  }
  if (!(o.min_fitness >= 0 && o.min_fitness <= 1)) {
    throw InvalidArgument("min_fitness", "must be in [0, 1]");
  }
  if (o.icp.with_scale) throw InvalidArgument("icp.with_scale", "must be false: poses are rigid");
}

// The world box of a scan's finite points under `pose`, grown by `margin` metres.
Eigen::AlignedBox3d world_box(const PointCloud& scan, const Eigen::Isometry3d& pose,
                              double margin) {
  Eigen::AlignedBox3d local;
  for (const auto& p : scan.points) {
    if (is_finite(p)) local.extend(p.cast<double>());
  }
  Eigen::AlignedBox3d world;
  if (local.isEmpty()) return world;
  for (int c = 0; c < 8; ++c) {
    world.extend(pose * local.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)));
  }
  world.min().array() -= margin;
  world.max().array() += margin;
  return world;
}

// Shared volume / the smaller box's volume.
double box_overlap(const Eigen::AlignedBox3d& a, const Eigen::AlignedBox3d& b) {
  if (a.isEmpty() || b.isEmpty()) return 0;
  const Eigen::AlignedBox3d both = a.intersection(b);
  if (both.isEmpty()) return 0;
  return both.volume() / std::min(a.volume(), b.volume());
}

bool usable(const PairwiseResult& r, double min_fitness) {
  if (!r.ok || !(r.fitness >= min_fitness)) return false;
  if (not_rigid(r.transform.matrix())) return false;
  return r.information.allFinite();
}

// Without initial poses the scans' frames are unrelated: poses come from the kept edges along a
// maximum spanning tree by fitness from the reference (Prim), those edges become the trusted
// backbone and every other edge a loop closure the graph may prune.
void chain_poses(PoseGraph& graph, std::vector<MultiwayEdge*>& kept, std::size_t reference) {
  const std::size_t n = graph.poses.size();
  std::vector<bool> placed(n, false);
  placed[reference] = true;
  for (auto& e : graph.edges) e.loop_closure = true;
  for (;;) {
    std::size_t best = graph.edges.size();
    for (std::size_t k = 0; k < graph.edges.size(); ++k) {
      const PoseGraphEdge& e = graph.edges[k];
      if (placed[e.from] == placed[e.to]) continue;
      if (best == graph.edges.size() || kept[k]->pairwise.fitness > kept[best]->pairwise.fitness) {
        best = k;
      }
    }
    if (best == graph.edges.size()) return;  // the rest is not linked to the reference
    PoseGraphEdge& e = graph.edges[best];
    if (placed[e.from]) {
      graph.poses[e.to] = graph.poses[e.from] * e.from_to_to.inverse();
      placed[e.to] = true;
    } else {
      graph.poses[e.from] = graph.poses[e.to] * e.from_to_to;
      placed[e.from] = true;
    }
    e.loop_closure = false;
    kept[best]->loop_closure = false;
  }
}

// A loop closure far from what the spanning tree says (a pair registered into the wrong basin:
// the bunny's front on its back) would drag the whole graph before pruning could see it: such
// closures are dropped before the solve. The tree's own drift is far below `limit`.
void drop_inconsistent_closures(PoseGraph& graph, std::vector<MultiwayEdge*>& kept, double limit) {
  std::vector<PoseGraphEdge> edges;
  std::vector<MultiwayEdge*> still;
  for (std::size_t k = 0; k < graph.edges.size(); ++k) {
    if (graph.edges[k].loop_closure &&
        pose_graph_edge_misfit(graph.edges[k], graph.poses) > limit) {
      kept[k]->status = MultiwayEdgeStatus::Pruned;
      continue;
    }
    edges.push_back(graph.edges[k]);
    still.push_back(kept[k]);
  }
  graph.edges = std::move(edges);
  kept = std::move(still);
}

}  // namespace

PairwiseRegistration icp_pairwise(const IcpOptions& icp) {
  return [icp](const PointCloud& source, const PointCloud& target,
               const Eigen::Isometry3d& initial) {
    IcpOptions o = icp;
    o.initial = SimilarityTransform::from_rigid(initial);
    const IcpResult icp_result = estimate_icp(source, target, o);
    PairwiseResult r;
    r.transform.linear() = icp_result.transform.rotation;
    r.transform.translation() = icp_result.transform.translation;
    r.fitness = icp_result.fitness;
    r.inlier_rmse = icp_result.inlier_rmse;
    r.ok = icp_result.correspondences >= 6;  // fewer cannot pin down six parameters
    if (r.ok) {
      r.information =
          estimate_information_matrix(source, target, r.transform, o.max_correspondence_distance);
    }
    return r;
  };
}

MultiwayResult register_multiway(std::span<const PointCloud> scans, const MultiwayOptions& options,
                                 const PairwiseRegistration& pairwise, const Progress& progress) {
  check_options(scans, options);
  const std::size_t n = scans.size();
  PoseGraph graph;
  graph.poses = options.initial_poses.empty()
                    ? std::vector<Eigen::Isometry3d>(n, Eigen::Isometry3d::Identity())
                    : options.initial_poses;
  const PairwiseRegistration step = pairwise ? pairwise : icp_pairwise(options.icp);

  std::vector<Eigen::AlignedBox3d> boxes;
  for (std::size_t i = 0; i < n; ++i) {
    boxes.push_back(world_box(scans[i], graph.poses[i], options.icp.max_correspondence_distance));
  }
  MultiwayResult result;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const bool odometry = j == i + 1;
      if (!odometry && box_overlap(boxes[i], boxes[j]) < options.min_box_overlap) continue;
      result.edges.push_back({.from = i, .to = j, .loop_closure = !odometry});
    }
  }
  for (std::size_t k = 0; k < result.edges.size(); ++k) {
    progress.check_cancelled();
    MultiwayEdge& e = result.edges[k];
    const Eigen::Isometry3d guess = graph.poses[e.to].inverse() * graph.poses[e.from];
    e.pairwise = step(scans[e.from], scans[e.to], guess);
    progress.update(static_cast<double>(k + 1) / static_cast<double>(result.edges.size() + 1),
                    "pairwise registration");
    if (!usable(e.pairwise, options.min_fitness)) continue;
    e.status = MultiwayEdgeStatus::Kept;
    graph.edges.push_back({.from = e.from,
                           .to = e.to,
                           .from_to_to = e.pairwise.transform,
                           .information = e.pairwise.information,
                           .loop_closure = e.loop_closure});
  }
  std::vector<MultiwayEdge*> in_graph;
  for (auto& e : result.edges) {
    if (e.status == MultiwayEdgeStatus::Kept) in_graph.push_back(&e);
  }
  if (options.initial_poses.empty()) {
    for (auto* e : in_graph) e->loop_closure = true;
    chain_poses(graph, in_graph, options.graph.reference_node);
    drop_inconsistent_closures(graph, in_graph, 4 * options.graph.edge_prune_threshold);
  }
  result.graph = optimize_pose_graph(graph, options.graph);
  for (std::size_t g : result.graph.pruned_edges) in_graph[g]->status = MultiwayEdgeStatus::Pruned;
  result.poses = result.graph.poses;
  progress.update(1.0, "pose graph");
  return result;
}

}  // namespace cloudforge
