#include "cloudforge/registration/pose_graph.hpp"

#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/transform.hpp"
#include "registration/pose_graph_solver.hpp"

namespace cloudforge {
namespace {

using registration::detail::edge_error;
using registration::detail::edge_point_weight;
using registration::detail::solve_pose_graph;
using registration::detail::unconnected_nodes;

void check_options(const PoseGraphOptions& o, std::size_t nodes) {
  if (o.max_iterations == 0) throw InvalidArgument("max_iterations", "must be > 0");
  if (!(o.robust_scale > 0) || !std::isfinite(o.robust_scale)) {
    throw InvalidArgument("robust_scale", "must be a finite distance > 0 metres");
  }
  if (!(o.edge_prune_threshold > 0)) {
    throw InvalidArgument("edge_prune_threshold", "must be > 0 metres (infinity: never prune)");
  }
  if (o.reference_node >= nodes) {
    throw InvalidArgument("reference_node", "is " + std::to_string(o.reference_node) +
                                                " but the graph has " + std::to_string(nodes) +
                                                " nodes");
  }
}

void check_information(const Matrix6d& m, const std::string& where) {
  if (!m.allFinite()) throw InvalidArgument(where, "information matrix is not finite");
  const double scale = m.cwiseAbs().maxCoeff();
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) {
    throw InvalidArgument(where, "information matrix is not symmetric");
  }
  const Eigen::SelfAdjointEigenSolver<Matrix6d> solver(m);
  if (solver.eigenvalues()(0) < -1e-9 * scale) {
    throw InvalidArgument(where, "information matrix is not positive semi-definite");
  }
}

void check_graph(const PoseGraph& g) {
  if (g.poses.empty()) throw InvalidArgument("graph", "has no nodes");
  for (std::size_t v = 0; v < g.poses.size(); ++v) {
    if (auto why = not_rigid(g.poses[v].matrix())) {
      throw InvalidArgument("poses[" + std::to_string(v) + "]", "is not rigid: " + *why);
    }
  }
  for (std::size_t i = 0; i < g.edges.size(); ++i) {
    const PoseGraphEdge& e = g.edges[i];
    const std::string where = "edges[" + std::to_string(i) + "]";
    if (e.from >= g.poses.size() || e.to >= g.poses.size()) {
      throw InvalidArgument(where, "names node " + std::to_string(std::max(e.from, e.to)) +
                                       " but the graph has " + std::to_string(g.poses.size()));
    }
    if (e.from == e.to)
      throw InvalidArgument(where, "joins node " + std::to_string(e.from) + " to itself");
    if (auto why = not_rigid(e.from_to_to.matrix())) {
      throw InvalidArgument(where, "measured transform is not rigid: " + *why);
    }
    check_information(e.information, where);
  }
}

}  // namespace

double pose_graph_edge_misfit(const PoseGraphEdge& edge, std::span<const Eigen::Isometry3d> poses) {
  const Vector6d e = edge_error(edge, poses[edge.from], poses[edge.to]);
  const double chi2 = std::max(0.0, e.dot(edge.information * e));
  return std::sqrt(chi2 / edge_point_weight(edge.information));
}

PoseGraphResult optimize_pose_graph(const PoseGraph& graph, const PoseGraphOptions& options) {
  check_graph(graph);
  check_options(options, graph.poses.size());
  std::vector<std::size_t> all(graph.edges.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  auto first = solve_pose_graph(graph, all, graph.poses, options);

  PoseGraphResult r;
  r.initial_cost = first.initial_cost;
  r.iterations = first.iterations;
  for (std::size_t i : all) {
    const PoseGraphEdge& e = graph.edges[i];
    const bool prune =
        e.loop_closure && pose_graph_edge_misfit(e, first.poses) > options.edge_prune_threshold;
    (prune ? r.pruned_edges : r.kept_edges).push_back(i);
  }
  auto last = std::move(first);
  if (!r.pruned_edges.empty()) {
    // Solve again without them, from the first solution; nodes now cut off from the reference
    // start again from their initial poses.
    std::vector<Eigen::Isometry3d> start = last.poses;
    for (std::size_t v : unconnected_nodes(graph, r.kept_edges, options.reference_node)) {
      start[v] = graph.poses[v];
    }
    auto second = solve_pose_graph(graph, r.kept_edges, start, options);
    r.iterations += second.iterations;
    second.converged = second.converged && last.converged;
    last = std::move(second);
  }
  r.poses = std::move(last.poses);
  r.final_cost = last.final_cost;
  r.converged = last.converged;
  r.unconnected_nodes = std::move(last.unconnected);
  for (const PoseGraphEdge& e : graph.edges)
    r.edge_misfit.push_back(pose_graph_edge_misfit(e, r.poses));
  return r;
}

}  // namespace cloudforge
