// RGB-D odometry: projective association and Gauss-Newton on point-to-plane (+ intensity)
// residuals, coarse to fine, with a lost-track verdict.
#include "cloudforge/rgbd/odometry.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

#include <Eigen/Eigenvalues>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/core/transform.hpp"
#include "rgbd/odometry_system.hpp"

namespace cloudforge {
namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

void check_options(const OdometryOptions& o) {
  if (auto why = not_rigid(o.initial.matrix())) throw InvalidArgument("initial", *why);
  if (o.iterations.empty()) throw InvalidArgument("iterations", "needs at least one level");
  for (std::size_t n : o.iterations) {
    if (n < 1) throw InvalidArgument("iterations", "each level needs >= 1 iteration");
  }
  auto positive = [](double x, const char* name, const char* unit) {
    if (!std::isfinite(x) || !(x > 0)) {
      throw InvalidArgument(name, std::string("must be finite and > 0 (") + unit + ")");
    }
  };
  positive(o.max_distance, "max_distance", "metres");
  positive(o.geometric_kernel_scale, "geometric_kernel_scale", "metres");
  positive(o.photometric_kernel_scale, "photometric_kernel_scale", "intensity units");
  positive(o.max_translation, "max_translation", "metres");
  positive(o.max_rotation_deg, "max_rotation_deg", "degrees");
  if (!std::isfinite(o.max_normal_angle_deg) || !(o.max_normal_angle_deg > 0) ||
      o.max_normal_angle_deg > 180) {
    throw InvalidArgument("max_normal_angle_deg", "must be in (0, 180] degrees");
  }
  if (!std::isfinite(o.photometric_weight) || o.photometric_weight < 0) {
    throw InvalidArgument("photometric_weight", "must be finite and >= 0");
  }
  if (!std::isfinite(o.min_step) || o.min_step < 0) {
    throw InvalidArgument("min_step", "must be finite and >= 0");
  }
  if (!std::isfinite(o.min_fitness) || o.min_fitness < 0 || o.min_fitness > 1) {
    throw InvalidArgument("min_fitness", "must be in [0, 1]");
  }
  if (!std::isfinite(o.min_condition) || o.min_condition < 0 || o.min_condition >= 1) {
    throw InvalidArgument("min_condition", "must be in [0, 1)");
  }
}

void check_pyramid(const RgbdPyramid& p, const char* name, std::size_t levels, bool photometric) {
  if (p.levels.size() < levels) {
    throw InvalidArgument(name, "pyramid has " + std::to_string(p.levels.size()) +
                                    " level(s), the options' iterations ask for " +
                                    std::to_string(levels));
  }
  for (std::size_t l = 0; l < levels; ++l) {
    const RgbdPyramidLevel& level = p.levels[l];
    const std::size_t n = std::size_t(level.intrinsics.width) * level.intrinsics.height;
    if (n == 0 || level.points.size() != n || level.normals.size() != n) {
      throw InvalidArgument(name, "pyramid level " + std::to_string(l) +
                                      " is inconsistent (make it with make_rgbd_pyramid)");
    }
    if (photometric && (level.intensity.size() != n || level.gradient_u.size() != n ||
                        level.gradient_v.size() != n)) {
      throw InvalidArgument(name, "has no intensity, which photometric_weight > 0 needs");
    }
  }
}

// The left-multiplied update exp(step) * t (rotation by angle-axis, translation added).
Eigen::Isometry3d apply_step(const Vector6d& step, const Eigen::Isometry3d& t) {
  const Eigen::Vector3d w = step.head<3>();
  const double angle = w.norm();
  Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();
  if (angle > 0) delta.linear() = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  delta.translation() = step.tail<3>();
  Eigen::Isometry3d out = delta * t;
  // Re-orthonormalise so many small steps never drift from a rotation.
  out.linear() = Eigen::Quaterniond(out.linear()).normalized().toRotationMatrix();
  return out;
}

// Eigen-decomposes the normal equations with rotations scaled to metres; solves by the
// pseudo-inverse that leaves the unconstrained directions alone. Returns the condition.
double solve(const detail::NormalEquations& eq, double depth_scale, double min_condition,
             Vector6d& step) {
  Vector6d s;
  s << depth_scale, depth_scale, depth_scale, 1, 1, 1;
  const Matrix6d h = s.asDiagonal() * eq.h * s.asDiagonal();
  const Vector6d b = s.asDiagonal() * eq.b;
  Eigen::SelfAdjointEigenSolver<Matrix6d> eig(h);
  const Vector6d values = eig.eigenvalues();
  const double largest = values(5);
  step.setZero();
  if (!(largest > 0)) return 0;
  for (int i = 0; i < 6; ++i) {
    if (values(i) <= min_condition * largest) continue;
    const Vector6d axis = eig.eigenvectors().col(i);
    step -= axis * (axis.dot(b) / values(i));
  }
  step = s.asDiagonal() * step;  // back from metres to radians for the rotation
  return std::max(0.0, values(0)) / largest;
}

std::string number(double x) {
  std::ostringstream out;
  out.precision(3);
  out << x;
  return out.str();
}

}  // namespace

OdometryResult estimate_rgbd_odometry(const RgbdPyramid& source, const RgbdPyramid& target,
                                      const OdometryOptions& options) {
  check_options(options);
  const std::size_t levels = options.iterations.size();
  const bool photometric = options.photometric_weight > 0;
  check_pyramid(source, "source", levels, photometric);
  check_pyramid(target, "target", levels, photometric);
  OdometryResult result;
  result.transform = options.initial;
  const std::size_t source_valid = source.valid_pixels();
  if (source_valid == 0 || target.valid_pixels() == 0) {
    result.status = TrackingStatus::NoValidDepth;
    result.reason = source_valid == 0 ? "the source frame has no valid depth"
                                      : "the target frame has no valid depth";
    return result;
  }
  const detail::AssociationParams params = detail::association_params(options);
  const double depth_scale = detail::mean_depth(source.levels.front());
  Eigen::Isometry3d t = options.initial;
  bool finest_converged = false;
  detail::NormalEquations finest;  // the finest level's last equations score the result
  for (std::size_t i = 0; i < levels; ++i) {
    const std::size_t l = levels - 1 - i;  // coarsest first
    for (std::size_t it = 0; it < options.iterations[i]; ++it) {
      detail::NormalEquations eq =
          detail::accumulate(source.levels[l], target.levels[l], t, params);
      ++result.iterations;
      const bool usable = eq.count >= 6;
      if (l == 0) finest = std::move(eq);
      if (!usable) break;
      Vector6d step;
      solve(l == 0 ? finest : eq, depth_scale, options.min_condition, step);
      if (!step.allFinite()) break;
      t = apply_step(step, t);
      if (step.head<3>().norm() + step.tail<3>().norm() < options.min_step) {
        if (l == 0) finest_converged = true;
        break;
      }
    }
  }
  // Scored from the last finest-level association, before its step (below min_step when
  // converged): one pass less than scoring again.
  const detail::NormalEquations& eq = finest;
  Vector6d unused;
  result.transform = t;
  result.converged = finest_converged;
  result.correspondences = eq.count;
  result.fitness = double(eq.count) / double(source_valid);
  result.rmse = eq.count > 0 ? std::sqrt(eq.geometric_squared / double(eq.count)) : 0;
  result.photometric_rmse =
      eq.count > 0 && photometric ? std::sqrt(eq.photometric_squared / double(eq.count)) : 0;
  result.condition = eq.count >= 6 ? solve(eq, depth_scale, options.min_condition, unused) : 0;
  result.information = eq.h;
  const double rotation_deg = Eigen::AngleAxisd(t.linear()).angle() * 180 / std::numbers::pi;
  const double translation = t.translation().norm();
  if (eq.count < options.min_correspondences) {
    result.status = TrackingStatus::TooFewCorrespondences;
    result.reason = std::to_string(eq.count) + " correspondences, fewer than min_correspondences " +
                    std::to_string(options.min_correspondences);
  } else if (result.fitness < options.min_fitness) {
    result.status = TrackingStatus::LowFitness;
    result.reason =
        "fitness " + number(result.fitness) + " below min_fitness " + number(options.min_fitness);
  } else if (result.condition < options.min_condition) {
    result.status = TrackingStatus::Degenerate;
    result.reason = "normal equations condition " + number(result.condition) +
                    " below min_condition " + number(options.min_condition) +
                    ": a motion is unconstrained (a plane without texture?)";
  } else if (translation > options.max_translation || rotation_deg > options.max_rotation_deg) {
    result.status = TrackingStatus::ExcessiveMotion;
    result.reason = "motion of " + number(translation) + " m and " + number(rotation_deg) +
                    " deg exceeds max_translation " + number(options.max_translation) +
                    " m or max_rotation_deg " + number(options.max_rotation_deg);
  } else {
    result.status = TrackingStatus::Tracked;
  }
  return result;
}

OdometryResult estimate_rgbd_odometry(const RgbdFrame& source, const RgbdFrame& target,
                                      const OdometryOptions& options) {
  check_options(options);
  const RgbdPyramidOptions pyramid{.levels = options.iterations.size()};
  auto build = [&](const RgbdFrame& frame, const std::string& name) {
    try {
      return make_rgbd_pyramid(frame, pyramid);
    } catch (const InvalidArgument& e) {  // name the frame, not make_rgbd_pyramid's argument
      throw InvalidArgument(name, e.what());
    }
  };
  return estimate_rgbd_odometry(build(source, "source"), build(target, "target"), options);
}

}  // namespace cloudforge
