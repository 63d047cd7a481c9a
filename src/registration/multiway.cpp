#include "cloudforge/registration/multiway.hpp"

#include <algorithm>
#include <cmath>
#include <map>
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

// A maximum spanning tree from the reference (Prim) by `better`, skipping `banned` edges: the
// poses it implies and which edges it uses.
struct Tree {
  std::vector<Eigen::Isometry3d> poses;
  std::vector<bool> uses;
};

template <class Better>
Tree spanning_tree(const PoseGraph& graph, std::size_t reference, const std::vector<bool>& banned,
                   Better better) {
  const std::size_t n = graph.poses.size(), none = graph.edges.size();
  Tree t{graph.poses, std::vector<bool>(graph.edges.size(), false)};
  std::vector<bool> placed(n, false);
  placed[reference] = true;
  for (;;) {
    std::size_t best = none;
    for (std::size_t k = 0; k < graph.edges.size(); ++k) {
      const PoseGraphEdge& e = graph.edges[k];
      if (banned[k] || placed[e.from] == placed[e.to]) continue;
      if (best == none || better(k, best)) best = k;
    }
    if (best == none) return t;  // the rest is not linked to the reference
    const PoseGraphEdge& e = graph.edges[best];
    if (placed[e.from]) {
      t.poses[e.to] = t.poses[e.from] * e.from_to_to.inverse();
    } else {
      t.poses[e.from] = t.poses[e.to] * e.from_to_to;
    }
    placed[e.from] = placed[e.to] = true;
    t.uses[best] = true;
  }
}

std::size_t consensus(const PoseGraph& graph, const Tree& t, double limit) {
  std::size_t agree = 0;
  for (const PoseGraphEdge& e : graph.edges) agree += pose_graph_edge_misfit(e, t.poses) <= limit;
  return agree;
}

// Without initial poses the scans' frames are unrelated, and a pair registered into a wrong
// basin (the bunny's front on its back) can score a high fitness. Spanning trees by fitness are
// scored by how many edges agree with their poses, and tree edges are banned one at a time while
// that consensus grows; the best tree gives the initial poses, its edges the trusted backbone,
// and every other edge is a loop closure the graph may prune.
void chain_poses(PoseGraph& graph, std::vector<MultiwayEdge*>& kept, std::size_t reference,
                 double limit) {
  const auto by_fitness = [&](std::size_t a, std::size_t b) {
    return kept[a]->pairwise.fitness > kept[b]->pairwise.fitness;
  };
  // Hill climbing over banned sets: ban the tree edge whose loss raises the consensus most.
  std::vector<bool> banned(graph.edges.size(), false);
  Tree best = spanning_tree(graph, reference, banned, by_fitness);
  std::size_t best_score = consensus(graph, best, limit);
  for (std::size_t round = 0; round < graph.poses.size(); ++round) {
    std::size_t pick = graph.edges.size();
    Tree pick_tree;
    for (std::size_t k = 0; k < graph.edges.size(); ++k) {
      if (!best.uses[k]) continue;
      banned[k] = true;
      Tree t = spanning_tree(graph, reference, banned, by_fitness);
      banned[k] = false;
      const std::size_t score = consensus(graph, t, limit);
      if (score > best_score) best_score = score, pick = k, pick_tree = std::move(t);
    }
    if (pick == graph.edges.size()) break;
    banned[pick] = true;
    best = std::move(pick_tree);
  }
  graph.poses = best.poses;
  for (std::size_t k = 0; k < graph.edges.size(); ++k) {
    graph.edges[k].loop_closure = !best.uses[k];
    kept[k]->loop_closure = !best.uses[k];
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
    chain_poses(graph, in_graph, options.graph.reference_node,
                4 * options.graph.edge_prune_threshold);
    drop_inconsistent_closures(graph, in_graph, 4 * options.graph.edge_prune_threshold);
  }
  result.graph = optimize_pose_graph(graph, options.graph);
  for (std::size_t g : result.graph.pruned_edges) in_graph[g]->status = MultiwayEdgeStatus::Pruned;
  result.poses = result.graph.poses;
  progress.update(1.0, "pose graph");
  return result;
}

}  // namespace cloudforge
