#include "registration/pose_graph_solver.hpp"

#include <array>
#include <cmath>
#include <memory>
#include <numeric>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <Eigen/Eigenvalues>

namespace cloudforge::registration::detail {
namespace {

// rho(s) of Geman-McClure on the squared residual s: a^2 s / (a^2 + s) (Ceres has none).
class GemanMcClureLoss final : public ceres::LossFunction {
 public:
  explicit GemanMcClureLoss(double a) : b_(a * a) {}
  void Evaluate(double s, double rho[3]) const override {
    const double d = b_ + s;
    rho[0] = b_ * s / d;
    rho[1] = b_ * b_ / (d * d);
    rho[2] = -2 * b_ * b_ / (d * d * d);
  }

 private:
  double b_;
};

// The Ceres loss of a kernel at scale `a` (nullptr: plain least squares).
ceres::LossFunction* loss_function(RobustKernel kernel, double a) {
  switch (kernel) {
    case RobustKernel::Huber:
      return new ceres::HuberLoss(a);
    case RobustKernel::Cauchy:
      return new ceres::CauchyLoss(a);
    case RobustKernel::Tukey:
      return new ceres::TukeyLoss(a);
    case RobustKernel::GemanMcClure:
      return new GemanMcClureLoss(a);
    case RobustKernel::None:
      break;
  }
  return nullptr;
}

// The square root W of an information matrix (W^T W = information), through its eigenvalues so
// that a rank-deficient (degenerate) one works too.
Matrix6d information_sqrt(const Matrix6d& information) {
  const Eigen::SelfAdjointEigenSolver<Matrix6d> solver(0.5 *
                                                       (information + information.transpose()));
  const Vector6d root = solver.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return root.asDiagonal() * solver.eigenvectors().transpose();
}

// Residual W * e of one edge over the quaternions (x, y, z, w) and translations of its two nodes.
struct EdgeResidual {
  Eigen::Quaterniond measured_inverse;
  Eigen::Vector3d measured_translation;
  Matrix6d weight;

  template <typename T>
  bool operator()(const T* q_from, const T* t_from, const T* q_to, const T* t_to, T* out) const {
    using Quat = Eigen::Quaternion<T>;
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Quat> qf(q_from), qt(q_to);
    const Eigen::Map<const Vec3> tf(t_from), tt(t_to);
    const Quat qt_inv = qt.conjugate();
    const Quat predicted = qt_inv * qf;           // P_to^-1 P_from, rotation
    const Vec3 predicted_t = qt_inv * (tf - tt);  // and translation
    const Quat error = predicted * measured_inverse.cast<T>();
    const Vec3 error_t = predicted_t - error * measured_translation.cast<T>();
    const std::array<T, 4> wxyz = {error.w(), error.x(), error.y(), error.z()};
    Eigen::Matrix<T, 6, 1> e;
    ceres::QuaternionToAngleAxis(wxyz.data(), e.data());
    e.template tail<3>() = error_t;
    Eigen::Map<Eigen::Matrix<T, 6, 1>> residual(out);
    residual = weight.cast<T>() * e;
    return true;
  }
};

// Union-find over the nodes, to hold one node of each component fixed.
std::size_t root_of(std::vector<std::size_t>& parent, std::size_t n) {
  while (parent[n] != n) n = parent[n] = parent[parent[n]];
  return n;
}

}  // namespace

Vector6d edge_error(const PoseGraphEdge& edge, const Eigen::Isometry3d& from_pose,
                    const Eigen::Isometry3d& to_pose) {
  const Eigen::Isometry3d error = to_pose.inverse() * from_pose * edge.from_to_to.inverse();
  Vector6d e;
  const Eigen::AngleAxisd aa(error.rotation());
  e.head<3>() = aa.angle() * aa.axis();
  e.tail<3>() = error.translation();
  return e;
}

double edge_point_weight(const Matrix6d& information) {
  const double w = information.bottomRightCorner<3, 3>().trace() / 3;
  return w > 0 ? w : 1.0;
}

namespace {

// Union-find labels of the nodes' components under `edges`.
std::vector<std::size_t> component_roots(const PoseGraph& graph,
                                         std::span<const std::size_t> edges) {
  std::vector<std::size_t> parent(graph.poses.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t i : edges) {
    parent[root_of(parent, graph.edges[i].from)] = root_of(parent, graph.edges[i].to);
  }
  std::vector<std::size_t> roots(parent.size());
  for (std::size_t v = 0; v < parent.size(); ++v) roots[v] = root_of(parent, v);
  return roots;
}

}  // namespace

std::vector<std::size_t> unconnected_nodes(const PoseGraph& graph,
                                           std::span<const std::size_t> edges,
                                           std::size_t reference) {
  const std::vector<std::size_t> roots = component_roots(graph, edges);
  std::vector<std::size_t> out;
  for (std::size_t v = 0; v < roots.size(); ++v) {
    if (roots[v] != roots[reference]) out.push_back(v);
  }
  return out;
}

SolveOutcome solve_pose_graph(const PoseGraph& graph, std::span<const std::size_t> edges,
                              std::span<const Eigen::Isometry3d> start,
                              const PoseGraphOptions& options) {
  const std::size_t n = graph.poses.size();
  const std::vector<std::size_t> roots = component_roots(graph, edges);
  // Fixed: the reference, and the lowest node of each component that lacks it.
  std::vector<bool> fixed(n, false), root_taken(n, false);
  fixed[options.reference_node] = true;
  root_taken[roots[options.reference_node]] = true;
  SolveOutcome out;
  for (std::size_t v = 0; v < n; ++v) {
    if (roots[v] != roots[options.reference_node]) out.unconnected.push_back(v);
    if (!root_taken[roots[v]]) root_taken[roots[v]] = fixed[v] = true;
  }

  // Parameters: quaternion (x, y, z, w) and translation per node.
  std::vector<std::array<double, 4>> q(n);
  std::vector<std::array<double, 3>> t(n);
  for (std::size_t v = 0; v < n; ++v) {
    const Eigen::Quaterniond r(start[v].rotation());
    Eigen::Map<Eigen::Quaterniond>(q[v].data()) = r.normalized();
    Eigen::Map<Eigen::Vector3d>(t[v].data()) = start[v].translation();
  }
  ceres::Problem problem;
  for (std::size_t i : edges) {
    const PoseGraphEdge& e = graph.edges[i];
    auto* cost = new ceres::AutoDiffCostFunction<EdgeResidual, 6, 4, 3, 4, 3>(
        new EdgeResidual{Eigen::Quaterniond(e.from_to_to.rotation()).normalized().conjugate(),
                         e.from_to_to.translation(), information_sqrt(e.information)});
    const double a = options.robust_scale * std::sqrt(edge_point_weight(e.information));
    ceres::LossFunction* loss = e.loop_closure ? loss_function(options.robust_kernel, a) : nullptr;
    problem.AddResidualBlock(cost, loss, q[e.from].data(), t[e.from].data(), q[e.to].data(),
                             t[e.to].data());
  }
  for (std::size_t v = 0; v < n; ++v) {
    if (!problem.HasParameterBlock(q[v].data())) continue;
    problem.SetManifold(q[v].data(), new ceres::EigenQuaternionManifold);
    if (fixed[v]) {
      problem.SetParameterBlockConstant(q[v].data());
      problem.SetParameterBlockConstant(t[v].data());
    }
  }
  out.poses.assign(start.begin(), start.end());
  if (problem.NumResidualBlocks() == 0) {
    out.converged = true;
    return out;
  }
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
  solver.num_threads = 1;  // the same bits on every machine load
  solver.max_num_iterations = static_cast<int>(options.max_iterations);
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  out.iterations = summary.iterations.size() > 0 ? summary.iterations.size() - 1 : 0;
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  for (std::size_t v = 0; v < n; ++v) {
    if (fixed[v] || !problem.HasParameterBlock(q[v].data())) continue;  // exactly as given
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear() = Eigen::Map<const Eigen::Quaterniond>(q[v].data()).normalized().toRotationMatrix();
    p.translation() = Eigen::Map<const Eigen::Vector3d>(t[v].data());
    out.poses[v] = p;
  }
  return out;
}

}  // namespace cloudforge::registration::detail
