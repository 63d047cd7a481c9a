#include "cloudforge/registration/register_pair.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Eigenvalues>

#include "cloudforge/features/normals.hpp"
#include "cloudforge/registration/global.hpp"
#include "cloudforge/search/kdtree.hpp"

namespace cloudforge {
namespace {

std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

Eigen::AlignedBox3d finite_box(const PointCloud& c) {
  Eigen::AlignedBox3d box;
  for (const auto& p : c.points) {
    if (is_finite(p)) box.extend(p.cast<double>());
  }
  return box;
}

double median_spacing(const PointCloud& c) {
  std::vector<Eigen::Vector3f> pts;
  for (const auto& p : c.points) {
    if (is_finite(p)) pts.push_back(p);
  }
  if (pts.size() < 2) return 0;
  const KdTree tree(pts);
  const std::size_t stride = std::max<std::size_t>(1, pts.size() / 2000);
  std::vector<double> d;
  std::vector<Neighbor> hood;
  for (std::size_t i = 0; i < pts.size(); i += stride) {
    tree.knn(pts[i], 2, hood);
    if (hood.size() == 2) d.push_back(std::sqrt(hood[1].squared_distance));
  }
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

// Normals for the metrics that need them, from the cloud's own neighbours, facing its sensor.
PointCloud with_normals(const PointCloud& c) {
  PointCloud out = c;
  add_normals(out, {.neighborhood = Neighborhood::knn(20)});
  return out;
}

bool metric_needs_normals(IcpMetric m) {
  return m == IcpMetric::PointToPlane || m == IcpMetric::Symmetric || m == IcpMetric::Colored;
}

}  // namespace

Trust assess_registration(const IcpResult& r, double finest_distance, double radius,
                          const TrustThresholds& t) {
  Trust out;
  if (!r.converged) out.reasons.push_back("ICP did not converge");
  if (r.fitness < t.min_fitness) {
    out.reasons.push_back("fitness " + number(r.fitness) + " < " + number(t.min_fitness) +
                          " (too little of the source lies on the target)");
  }
  if (r.inlier_rmse > t.max_rmse * finest_distance) {
    out.reasons.push_back("inlier RMSE " + number(r.inlier_rmse) + " m > " +
                          number(t.max_rmse * finest_distance) + " m");
  }
  if (!r.unconstrained.empty()) {
    out.reasons.push_back(std::to_string(r.unconstrained.size()) +
                          " direction(s) of motion are unconstrained by the geometry");
  }
  Eigen::Matrix<double, 6, 1> s;
  s << radius, radius, radius, 1, 1, 1;
  const Matrix6d scaled =
      s.cwiseInverse().asDiagonal() * r.information * s.cwiseInverse().asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(scaled);
  const double largest = eig.eigenvalues().maxCoeff(), smallest = eig.eigenvalues().minCoeff();
  if (!(largest > 0) || smallest / largest < t.min_information_ratio) {
    out.reasons.push_back("information matrix near-singular (eigenvalue ratio " +
                          number(largest > 0 ? smallest / largest : 0) + ")");
  }
  out.trusted = out.reasons.empty();
  return out;
}

double auto_voxel_size(const PointCloud& a, const PointCloud& b) {
  const double diagonal =
      std::max(finite_box(a).diagonal().norm(), finite_box(b).diagonal().norm());
  return std::max({median_spacing(a), median_spacing(b), diagonal / 200});
}

std::vector<IcpLevel> reaching_levels(double v, double d) {
  const double coarse = std::max(v, d / 50);
  std::vector<IcpLevel> levels;
  for (int l = 0; l < 4; ++l) {
    const double f = l / 3.0;  // 0 coarsest .. 1 finest, geometric in between
    levels.push_back({coarse * std::pow(v / coarse, f), (d / 4) * std::pow(2 * v / (d / 4), f),
                      l == 3 ? 30u : 40u});
  }
  levels.back().voxel_size = v;
  return levels;
}

PairRegistration register_pair(const PointCloud& source_in, const PointCloud& target_in,
                               const PairRegistrationOptions& o, const Progress& progress) {
  PairRegistration out;
  const bool want_normals = metric_needs_normals(o.metric);
  PointCloud source = source_in, target = target_in;
  if ((want_normals || !o.initial) && (!source.has_normals() || !target.has_normals())) {
    if (!source.has_normals()) source = with_normals(source_in);
    if (!target.has_normals()) target = with_normals(target_in);
    out.normals_estimated = true;
  }
  out.voxel_size = o.voxel_size > 0 ? o.voxel_size : auto_voxel_size(source, target);
  const double diagonal =
      std::max(finite_box(source).diagonal().norm(), finite_box(target).diagonal().norm());
  SimilarityTransform start;
  if (o.initial) {
    start = *o.initial;
  } else {
    GlobalOptions g{.method = o.global_method,
                    .voxel_size = std::max(out.voxel_size, diagonal / 40)};
    g.ransac.seed = o.seed;
    g.fgr.seed = o.seed;
    const GlobalResult global = register_global(source, target, g, progress);
    out.global_used = true;
    out.global_fitness = global.fitness;
    if (global.valid) start = global.transform;
  }
  out.levels = reaching_levels(out.voxel_size, diagonal);
  IcpOptions icp{.initial = start, .metric = o.metric, .kernel = o.kernel};
  icp.pyramid = out.levels;
  out.fine = estimate_icp(source, target, icp, progress);
  out.transform = out.fine.transform;
  out.trust = assess_registration(out.fine, out.levels.back().max_correspondence_distance,
                                  finite_box(source).diagonal().norm() / 2, o.trust);
  if (out.global_used && !out.trust.trusted) {
    out.trust.reasons.push_back("global registration fitness " + number(out.global_fitness));
  }
  return out;
}

}  // namespace cloudforge
