// Pose graphs with known truth: a ring of scans with noisy odometry, one correct loop closure and
// one wrong one that must be pruned; exact graphs solved exactly; the gauge, cut-off nodes, bad
// input and thread counts.
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/registration/pose_graph.hpp"
#include "support/shapes.hpp"

namespace cloudforge {
namespace {

constexpr std::size_t kNodes = 8;

Eigen::Isometry3d pose(double degrees, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = Eigen::AngleAxisd(degrees * M_PI / 180, axis.normalized()).matrix();
  p.translation() = t;
  return p;
}

double rotation_error_deg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.rotation().transpose() * b.rotation()).angle() * 180 / M_PI;
}

// Scans on a circle of 2 m, each facing along it.
std::vector<Eigen::Isometry3d> ring_truth() {
  std::vector<Eigen::Isometry3d> truth;
  for (std::size_t i = 0; i < kNodes; ++i) {
    const double a = 2 * M_PI * static_cast<double>(i) / kNodes;
    truth.push_back(pose(a * 180 / M_PI + 90, {0, 0, 1}, {2 * std::cos(a), 2 * std::sin(a), 0}));
  }
  return truth;
}

// The information of 500 points spread over a metre: realistic weights for every edge.
Matrix6d scan_information() {
  const PointCloud s = test::bumpy_sphere(500, 2);
  return estimate_information_matrix(s, s, Eigen::Isometry3d::Identity(), 0.01);
}

Eigen::Isometry3d relative(const std::vector<Eigen::Isometry3d>& p, std::size_t from,
                           std::size_t to) {
  return p[to].inverse() * p[from];
}

struct Ring {
  std::vector<Eigen::Isometry3d> truth;
  PoseGraph graph;
  std::size_t good_closure = 0, wrong_closure = 0;  // edge indices
};

// Odometry i -> i+1 off by 0.5 degree and 1 cm each; the start poses chain the odometry.
Ring noisy_ring(bool with_wrong_closure = true) {
  Ring r;
  r.truth = ring_truth();
  const Matrix6d info = scan_information();
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0, 1);
  auto random_unit = [&] { return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized(); };
  r.graph.poses.push_back(r.truth[0]);
  for (std::size_t i = 0; i + 1 < kNodes; ++i) {
    const Eigen::Isometry3d noise = pose(0.5, random_unit(), 0.01 * random_unit());
    const Eigen::Isometry3d measured = noise * relative(r.truth, i, i + 1);
    r.graph.edges.push_back({.from = i, .to = i + 1, .from_to_to = measured, .information = info});
    r.graph.poses.push_back(r.graph.poses.back() * measured.inverse());
  }
  r.good_closure = r.graph.edges.size();
  r.graph.edges.push_back({.from = kNodes - 1,
                           .to = 0,
                           .from_to_to = relative(r.truth, kNodes - 1, 0),
                           .information = info,
                           .loop_closure = true});
  if (with_wrong_closure) {
    r.wrong_closure = r.graph.edges.size();
    r.graph.edges.push_back(
        {.from = 2,
         .to = 6,
         .from_to_to = pose(30, {1, 1, 0}, {0.5, 0, 0.2}) * relative(r.truth, 2, 6),
         .information = info,
         .loop_closure = true});
  }
  return r;
}

struct Errors {
  double rotation_deg = 0, translation = 0;  // the worst node
};

Errors worst_error(const std::vector<Eigen::Isometry3d>& poses,
                   const std::vector<Eigen::Isometry3d>& truth) {
  Errors e;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    e.rotation_deg = std::max(e.rotation_deg, rotation_error_deg(poses[i], truth[i]));
    e.translation =
        std::max(e.translation, (poses[i].translation() - truth[i].translation()).norm());
  }
  return e;
}

TEST(PoseGraph, ALoopClosureCorrectsTheDriftAndTheWrongOneIsPruned) {
  const Ring r = noisy_ring();
  const Errors drift = worst_error(r.graph.poses, r.truth);
  const PoseGraphResult out = optimize_pose_graph(r.graph);
  EXPECT_TRUE(out.converged);
  EXPECT_EQ(out.pruned_edges, std::vector<std::size_t>{r.wrong_closure});
  EXPECT_EQ(out.kept_edges.size(), r.graph.edges.size() - 1);
  EXPECT_GT(out.edge_misfit[r.wrong_closure], 0.3);  // metres
  EXPECT_LT(out.edge_misfit[r.good_closure], 0.02);
  const Errors e = worst_error(out.poses, r.truth);
  EXPECT_LT(e.translation, 0.5 * drift.translation);
  EXPECT_LT(e.translation, 0.04) << "dead reckoning: " << drift.translation;  // 3.0 cm, 8.0
  // 0.5 degree per edge: the ring's middle keeps about sqrt(7 / 4) of it (0.79; dead reckoning 2).
  EXPECT_LT(e.rotation_deg, 0.5 * drift.rotation_deg);
  EXPECT_LT(e.rotation_deg, 1.0) << "dead reckoning: " << drift.rotation_deg;
  EXPECT_LT(out.final_cost, out.initial_cost);
  EXPECT_EQ(out.poses[0].matrix(), r.graph.poses[0].matrix());  // the reference stays put
}

TEST(PoseGraph, TheWrongClosureWouldBendTheRingWithoutRobustnessAndPruning) {
  const Ring r = noisy_ring();
  const PoseGraphResult out = optimize_pose_graph(
      r.graph, {.robust_kernel = RobustKernel::None,
                .edge_prune_threshold = std::numeric_limits<double>::infinity()});
  EXPECT_TRUE(out.pruned_edges.empty());
  EXPECT_GT(worst_error(out.poses, r.truth).translation, 0.1);
}

TEST(PoseGraph, AConsistentGraphIsSolvedExactly) {
  Ring r = noisy_ring(false);
  for (auto& e : r.graph.edges) e.from_to_to = relative(r.truth, e.from, e.to);
  // The start is the noisy chain; the measurements are now exact.
  for (auto kernel : {RobustKernel::None, RobustKernel::Huber, RobustKernel::Cauchy,
                      RobustKernel::Tukey, RobustKernel::GemanMcClure}) {
    const PoseGraphResult out = optimize_pose_graph(r.graph, {.robust_kernel = kernel});
    EXPECT_TRUE(out.converged);
    const Errors e = worst_error(out.poses, r.truth);
    EXPECT_LT(e.translation, 1e-6);
    EXPECT_LT(e.rotation_deg, 1e-5);
    EXPECT_LT(out.final_cost, 1e-9);
  }
}

TEST(PoseGraph, NodesCutOffFromTheReferenceKeepTheirStart) {
  PoseGraph g;
  g.poses = {pose(0, {0, 0, 1}, {0, 0, 0}), pose(10, {0, 0, 1}, {1, 0, 0}),
             pose(20, {0, 1, 0}, {2, 0, 0}), pose(30, {1, 0, 0}, {3, 0, 0})};
  const Matrix6d info = Matrix6d::Identity() * 100;
  g.edges.push_back(
      {.from = 0, .to = 1, .from_to_to = pose(1, {0, 0, 1}, {0.1, 0, 0}), .information = info});
  g.edges.push_back(
      {.from = 2, .to = 3, .from_to_to = pose(2, {0, 0, 1}, {0, 0.1, 0}), .information = info});
  const PoseGraphResult out = optimize_pose_graph(g, {.reference_node = 1});
  EXPECT_EQ(out.unconnected_nodes, (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(out.poses[1].matrix(), g.poses[1].matrix());
  EXPECT_EQ(out.poses[2].matrix(), g.poses[2].matrix());  // its component's first node
  // Each component is still solved: node 3 now agrees with its edge to node 2.
  EXPECT_LT(out.edge_misfit[1], 1e-6);
  EXPECT_LT(out.edge_misfit[0], 1e-6);
}

TEST(PoseGraph, BadGraphsAndOptionsAreRefused) {
  const Ring r = noisy_ring();
  auto with = [&](auto change) {
    PoseGraph g = r.graph;
    change(g);
    return g;
  };
  EXPECT_THROW(optimize_pose_graph(PoseGraph{}), InvalidArgument);
  EXPECT_THROW(optimize_pose_graph(with([](PoseGraph& g) { g.edges[0].to = 99; })),
               InvalidArgument);
  EXPECT_THROW(optimize_pose_graph(with([](PoseGraph& g) { g.edges[0].to = g.edges[0].from; })),
               InvalidArgument);
  EXPECT_THROW(optimize_pose_graph(with([](PoseGraph& g) { g.edges[1].information(0, 1) += 1; })),
               InvalidArgument);
  EXPECT_THROW(optimize_pose_graph(with([](PoseGraph& g) { g.edges[1].information *= -1; })),
               InvalidArgument);
  EXPECT_THROW(optimize_pose_graph(with([](PoseGraph& g) { g.poses[3].linear() *= 1.01; })),
               InvalidArgument);
  EXPECT_THROW(
      optimize_pose_graph(with([](PoseGraph& g) { g.edges[2].from_to_to.linear() *= -1; })),
      InvalidArgument);
  EXPECT_THROW(optimize_pose_graph(r.graph, {.max_iterations = 0}), InvalidArgument);
  EXPECT_THROW(optimize_pose_graph(r.graph, {.robust_scale = 0}), InvalidArgument);
  EXPECT_THROW(optimize_pose_graph(r.graph, {.edge_prune_threshold = 0}), InvalidArgument);
  EXPECT_THROW(optimize_pose_graph(r.graph, {.reference_node = kNodes}), InvalidArgument);
}

TEST(PoseGraph, SameBitsWhateverTheThreadCount) {
  const Ring r = noisy_ring();
  set_thread_limit(1);
  const PoseGraphResult one = optimize_pose_graph(r.graph);
  set_thread_limit(4);
  const PoseGraphResult four = optimize_pose_graph(r.graph);
  set_thread_limit(0);
  for (std::size_t i = 0; i < kNodes; ++i) EXPECT_EQ(one.poses[i].matrix(), four.poses[i].matrix());
  EXPECT_EQ(one.final_cost, four.final_cost);
  EXPECT_EQ(one.iterations, four.iterations);
}

}  // namespace
}  // namespace cloudforge
