#include "cloudforge/registration/register_pair.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <unordered_set>

#include <Eigen/Eigenvalues>

#include "cloudforge/core/error.hpp"
#include "cloudforge/registration/global.hpp"
#include "registration/local_frame.hpp"
#include "registration/rotation_search.hpp"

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

// The typical point spacing of a scanned surface, without a search tree: the points of a
// surface crossing m voxels of edge c cover about m c^2, so n points lie about sqrt(m c^2 / n)
// apart.
double surface_spacing(const PointCloud& c, double diagonal) {
  const double cell = diagonal / 50;
  std::unordered_set<std::uint64_t> occupied;
  std::size_t n = 0;
  for (const auto& p : c.points) {
    if (!is_finite(p)) continue;
    ++n;
    const auto key = [&](float x) {
      return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(x / cell)) & 0x1fffff);
    };
    occupied.insert(key(p.x()) << 42 | key(p.y()) << 21 | key(p.z()));
  }
  return n ? cell * std::sqrt(static_cast<double>(occupied.size()) / static_cast<double>(n)) : 0;
}

bool metric_needs_normals(IcpMetric m) {
  return m == IcpMetric::PointToPlane || m == IcpMetric::Symmetric || m == IcpMetric::Colored;
}

}  // namespace

static PairRegistration register_local(const PointCloud& source, const PointCloud& target,
                                       const PairRegistrationOptions& o, const Progress& progress);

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
  if (std::isfinite(r.surface_fitness) && r.fitness > 0 &&
      r.surface_fitness < t.min_surface_share * r.fitness) {
    out.reasons.push_back("only " + number(r.surface_fitness / r.fitness) +
                          " of the pairs lie on the target's surface (< " +
                          number(t.min_surface_share) + "): the surfaces cross, not meet");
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
  if (!(diagonal > 0)) return 1e-3;  // a single point: any size; estimate_icp refuses it
  return std::max({surface_spacing(a, diagonal), surface_spacing(b, diagonal), diagonal / 100});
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
  for (const auto& [c, which] :
       {std::pair{&source_in, "source"}, std::pair{&target_in, "target"}}) {
    std::size_t finite = 0;
    for (const auto& p : c->points) finite += is_finite(p);
    if (finite < 3) {
      throw InvalidArgument(
          which, "has " + std::to_string(finite) + " finite points; registration needs at least 3");
    }
  }
  if (!source_in.has_origin() && !target_in.has_origin()) {
    return register_local(source_in, target_in, o, progress);
  }
  using registration::detail::in_frame_of;
  const Eigen::Vector3d origin = target_in.origin;
  PairRegistrationOptions local = o;
  if (o.initial) local.initial = registration::detail::to_local(*o.initial, origin);
  PairRegistration r = register_local(in_frame_of(source_in, origin),
                                      in_frame_of(target_in, origin), local, progress);
  r.transform = registration::detail::to_world(r.transform, origin);
  r.fine.transform = r.transform;
  return r;
}

static PairRegistration register_local(const PointCloud& source, const PointCloud& target,
                                       const PairRegistrationOptions& o, const Progress& progress) {
  PairRegistration out;
  const bool want_normals = metric_needs_normals(o.metric);
  // Missing normals are estimated per pyramid level, on the level's points (and by
  // register_global on its own downsampled clouds): never on the full clouds.
  out.normals_estimated = want_normals && (!source.has_normals() || !target.has_normals());
  out.voxel_size = o.voxel_size > 0 ? o.voxel_size : auto_voxel_size(source, target);
  const double diagonal =
      std::max(finite_box(source).diagonal().norm(), finite_box(target).diagonal().norm());
  SimilarityTransform start;
  bool global_valid = false;
  if (o.initial) {
    start = *o.initial;
  } else {
    GlobalOptions g{.method = o.global_method,
                    .voxel_size = std::max(out.voxel_size, diagonal / 40)};
    g.ransac.seed = o.seed;
    g.fgr.seed = o.seed;
    const GlobalResult global = register_global(source, target, g, progress.part(0, 0.3));
    out.global_used = true;
    out.global_fitness = global.fitness;
    if (global.valid) start = global.transform;
    global_valid = global.valid;
  }
  const std::vector<IcpLevel> reaching = reaching_levels(out.voxel_size, diagonal);
  // A global result is already within a few of its voxels: the farthest-reaching level is not
  // needed (12% faster on the bunny trials, same results; the rotation search still has it).
  out.levels = reaching;
  if (global_valid) out.levels.erase(out.levels.begin());
  const double radius = finite_box(source).diagonal().norm() / 2;
  const IcpOptions icp{.metric = o.metric, .kernel = o.kernel, .estimate_normals = true};
  IcpOptions first = icp;
  first.initial = start;
  first.pyramid = out.levels;
  const double fine_begin = out.global_used ? 0.3 : 0;
  out.fine =
      estimate_icp(source, target, first, progress.part(fine_begin, o.search_rotations ? 0.4 : 1));
  out.trust =
      assess_registration(out.fine, out.levels.back().max_correspondence_distance, radius, o.trust);
  if (!out.trust.trusted && o.search_rotations) {
    const registration::detail::RotationSearch search{
        .turns = out.global_used ? search_rotation_set({90, 180}, 16)
                                 : search_rotation_set({40, 80}, 12),
        .levels = reaching,
        .icp = icp,
        .radius = radius,
        .trust = o.trust};
    registration::detail::SearchOutcome found = registration::detail::search_rotations(
        source, target, start, search, progress.part(0.4, 1));
    out.starts_searched = found.starts;
    if (found.best) {
      out.fine = std::move(*found.best);
      out.trust = std::move(found.trust);
      out.search_replaced = true;
      out.levels = reaching;
    }
  }
  out.transform = out.fine.transform;
  return out;
}

}  // namespace cloudforge
