#include "cloudforge/registration/icp.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "registration/icp_cloud.hpp"
#include "registration/icp_steps.hpp"

namespace cloudforge {
namespace {

using registration::detail::IcpCloud;
using registration::detail::Pairs;

void check_distance(const char* name, double d) {
  if (!(d > 0) || !std::isfinite(d)) {
    throw InvalidArgument(name, "must be a finite distance > 0 metres");
  }
}

void check_options(const IcpOptions& o) {
  check_distance("max_correspondence_distance", o.max_correspondence_distance);
  if (!(o.kept_fraction > 0 && o.kept_fraction <= 1)) {
    throw InvalidArgument("kept_fraction", "must be in (0, 1]");
  }
  if (!(o.relative_rmse_change >= 0 && o.relative_rmse_change < 1)) {
    throw InvalidArgument("relative_rmse_change", "must be in [0, 1)");
  }
  if (!(o.min_step >= 0) || !std::isfinite(o.min_step)) {
    throw InvalidArgument("min_step", "must be a finite distance >= 0 metres");
  }
  if (!(o.max_normal_angle_deg > 0 && o.max_normal_angle_deg <= 180)) {
    throw InvalidArgument("max_normal_angle_deg", "must be in (0, 180] degrees");
  }
  if (!(o.kernel_scale >= 0) || !std::isfinite(o.kernel_scale)) {
    throw InvalidArgument("kernel_scale", "must be a finite distance >= 0 metres (0 = adaptive)");
  }
  if (o.with_scale && o.metric != IcpMetric::PointToPoint) {
    throw InvalidArgument("with_scale", "is only possible with point_to_point ICP");
  }
  Eigen::Matrix4d unscaled = o.initial.matrix();
  unscaled.topLeftCorner<3, 3>() = o.initial.rotation;
  if (!unscaled.allFinite() || not_rigid(unscaled) || !(o.initial.scale > 0) ||
      !std::isfinite(o.initial.scale) || (!o.with_scale && o.initial.scale != 1)) {
    throw InvalidArgument("initial", o.with_scale ? "must be a rotation, a scale > 0 and a "
                                                    "finite translation"
                                                  : "must be rigid (orthonormal rotation "
                                                    "within 1e-4, det > 0, scale 1)");
  }
  if (!(o.photometric_weight >= 0 && o.photometric_weight <= 1)) {
    throw InvalidArgument("photometric_weight", "must be in [0, 1]");
  }
  if (o.covariance_neighbors < 3 || o.gradient_neighbors < 3) {
    throw InvalidArgument(
        o.covariance_neighbors < 3 ? "covariance_neighbors" : "gradient_neighbors",
        "must be at least 3");
  }
  for (const IcpLevel& l : o.pyramid) {
    if (!(l.voxel_size >= 0) || !std::isfinite(l.voxel_size)) {
      throw InvalidArgument("pyramid", "voxel sizes must be finite and >= 0 metres");
    }
    check_distance("pyramid", l.max_correspondence_distance);
  }
}

// How far a step moves the source: the largest motion of its bounding box's corners.
double step_size(const SimilarityTransform& a, const SimilarityTransform& b,
                 const Eigen::AlignedBox3d& box) {
  double most = 0;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d corner = box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
    most = std::max(most, (a.apply(corner) - b.apply(corner)).norm());
  }
  return most;
}

Eigen::AlignedBox3d bounds(const IcpCloud& c) {
  Eigen::AlignedBox3d box;
  for (const auto& p : c.points) box.extend(p.cast<double>());
  return box;
}

// The pairs' fitness and RMSE, for relative_rmse_change.
struct Fit {
  double fitness = 0, rmse = 0;
};

Fit fit_of(const Pairs& pairs, std::size_t n) {
  double sum = 0;
  for (double d : pairs.distance) sum += d * d;
  return {static_cast<double>(pairs.size()) / static_cast<double>(n),
          std::sqrt(sum / static_cast<double>(pairs.size()))};
}

bool settled(const Fit& now, const Fit& before, double change) {
  return std::abs(now.fitness - before.fitness) < change &&
         std::abs(now.rmse - before.rmse) < change * before.rmse;
}

struct LevelOutcome {
  std::size_t iterations = 0;
  bool converged = false;
};

LevelOutcome run_level(const IcpCloud& src, const IcpCloud& dst, const IcpLevel& level,
                       const IcpOptions& o, SimilarityTransform& t, const Progress& progress,
                       const std::string& label) {
  const Eigen::AlignedBox3d box = bounds(src);
  // The adaptive scale never collapses below a thousandth of the correspondence distance.
  const double scale_floor = 1e-3 * level.max_correspondence_distance;
  LevelOutcome out;
  SimilarityTransform before = t;
  Fit last_fit;
  for (std::size_t it = 0; it < level.max_iterations; ++it) {
    progress.check_cancelled();
    const Pairs pairs =
        registration::detail::correspond(src, t, dst, level.max_correspondence_distance, o);
    if (pairs.size() < 3) break;       // flagged: not converged
    if (o.relative_rmse_change > 0) {  // off by default: no pass over the pairs then
      const Fit fit = fit_of(pairs, src.points.size());
      if (it > 0 && settled(fit, last_fit, o.relative_rmse_change)) {
        out.converged = true;
        break;
      }
      last_fit = fit;
    }
    double k = o.kernel_scale;
    if (o.kernel != RobustKernel::None && k == 0) {
      k = adaptive_kernel_scale(
          o.kernel, registration::detail::pair_residuals(src, dst, t, pairs, o), scale_floor);
    }
    SimilarityTransform next;
    try {
      next = registration::detail::icp_step(src, dst, t, pairs, o, k);
    } catch (const InvalidArgument&) {
      break;  // degenerate pairs (all on a line, or no motion constrained): stop, flagged
    }
    const double moved = step_size(next, t, box);
    // A 2-cycle (the pairs flip between two sets) is as far as ICP gets: stop there too.
    const bool cycling = it > 0 && step_size(next, before, box) <= o.min_step;
    before = t;
    t = next;
    out.iterations = it + 1;
    progress.update(
        static_cast<double>(it + 1) / static_cast<double>(level.max_iterations),
        label + " iteration " + std::to_string(it + 1) + " pairs " + std::to_string(pairs.size()));
    if (moved <= o.min_step || cycling) {
      out.converged = true;
      break;
    }
  }
  return out;
}

// Fitness, RMSE, information and unconstrained directions at the finest level.
void score(IcpResult& r, const IcpCloud& src, const IcpCloud& dst, double distance,
           const IcpOptions& options) {
  IcpOptions plain = options;
  plain.max_normal_angle_deg = 180;  // every pair within the distance counts
  const Pairs pairs = registration::detail::correspond(src, r.transform, dst, distance, plain);
  r.correspondences = pairs.size();
  r.fitness = static_cast<double>(pairs.size()) / static_cast<double>(src.points.size());
  double sum = 0;
  for (double d : pairs.distance) sum += d * d;
  r.inlier_rmse = pairs.size() ? std::sqrt(sum / static_cast<double>(pairs.size())) : 0;
  if (r.transform.scale == 1) {  // the pairs just found: no second search
    std::vector<Eigen::Vector3f> q(pairs.size());
    for (std::size_t k = 0; k < pairs.size(); ++k) q[k] = dst.points[pairs.target[k]];
    r.information = point_to_point_information(q);
  }
  if (!dst.normals.empty()) {
    double plane_sum = 0;
    std::size_t on_surface = 0;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const Eigen::Vector3d q = dst.points[pairs.target[k]].cast<double>();
      const double e = dst.normals[pairs.target[k]].cast<double>().dot(
          r.transform.apply(src.points[pairs.source[k]].cast<double>()) - q);
      plane_sum += e * e;
      on_surface += std::abs(e) <= distance / 4;
    }
    r.plane_rmse = pairs.size() ? std::sqrt(plane_sum / static_cast<double>(pairs.size())) : 0;
    r.surface_fitness = static_cast<double>(on_surface) / static_cast<double>(src.points.size());
    r.unconstrained = registration::detail::unconstrained_directions(
        src, dst, r.transform, pairs, std::max(0.5 * bounds(src).diagonal().norm(), 1e-9), 1e-3);
  }
}

}  // namespace

std::vector<IcpLevel> multiscale_levels(double v) {
  check_distance("voxel_size", v);
  return {{4 * v, 8 * v, 40}, {2 * v, 4 * v, 30}, {v, 2 * v, 20}};
}

IcpResult estimate_icp(const PointCloud& source, const PointCloud& target,
                       const IcpOptions& options, const Progress& progress) {
  check_options(options);
  std::vector<IcpLevel> levels = options.pyramid;
  if (levels.empty()) {
    levels.push_back({0, options.max_correspondence_distance, options.max_iterations});
  }
  IcpResult r;
  r.transform = options.initial;
  IcpCloud src, dst;  // after the loop: the finest level's, which the result is scored on
  for (std::size_t l = 0; l < levels.size(); ++l) {
    src = registration::detail::prepare_icp_cloud(source, levels[l].voxel_size, options, false,
                                                  "source");
    dst = registration::detail::prepare_icp_cloud(target, levels[l].voxel_size, options, true,
                                                  "target");
    const std::string label =
        "icp level " + std::to_string(l + 1) + "/" + std::to_string(levels.size());
    const double n = static_cast<double>(levels.size());
    const LevelOutcome o =
        run_level(src, dst, levels[l], options, r.transform,
                  progress.part(static_cast<double>(l) / n, static_cast<double>(l + 1) / n), label);
    r.iterations += o.iterations;
    r.converged = o.converged;
  }
  score(r, src, dst, levels.back().max_correspondence_distance, options);
  return r;
}

}  // namespace cloudforge
