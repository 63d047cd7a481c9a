#include "cloudforge/sfm/bundle_adjustment.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include <ceres/ceres.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/sfm/camera_models.hpp"

namespace cloudforge {
namespace {

struct ReprojectionError {
  CameraModel model;
  Eigen::Vector2d observed;

  template <typename T>
  bool operator()(const T* q, const T* t, const T* camera, const T* point, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> rotation(q);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> translation(t), world(point);
    const Eigen::Matrix<T, 3, 1> x = rotation * world + translation;
    T pixel[2];
    camera_project(model, camera, x.data(), pixel);
    residual[0] = pixel[0] - T(observed.x());
    residual[1] = pixel[1] - T(observed.y());
    return true;
  }
};

template <int N>
ceres::CostFunction* make_cost(CameraModel model, const Eigen::Vector2d& observed) {
  return new ceres::AutoDiffCostFunction<ReprojectionError, 2, 4, 3, N, 3>(
      new ReprojectionError{model, observed});
}

ceres::CostFunction* cost_for(CameraModel model, const Eigen::Vector2d& observed) {
  switch (camera_num_params(model)) {
    case 3:
      return make_cost<3>(model, observed);
    case 4:
      return make_cost<4>(model, observed);
    case 5:
      return make_cost<5>(model, observed);
    default:
      return make_cost<8>(model, observed);
  }
}

double observation_error2(const SfmReconstruction& model, const SfmObservation& o,
                          const Eigen::Vector3d& x) {
  const SfmImage& image = model.images[o.image];
  return (camera_project(model.cameras[image.camera], image.pose.to_camera(x)) -
          image.points[o.keypoint])
      .squaredNorm();
}

bool observation_valid(const SfmReconstruction& model, const SfmObservation& o) {
  return o.image < model.images.size() && model.images[o.image].registered &&
         o.keypoint < model.images[o.image].points.size();
}

}  // namespace

double reprojection_rms(const SfmReconstruction& model) {
  double sum = 0;
  std::size_t count = 0;
  for (const SfmPoint& p : model.points) {
    for (const SfmObservation& o : p.track) {
      if (!observation_valid(model, o)) continue;
      sum += observation_error2(model, o, p.position);
      ++count;
    }
  }
  return count == 0 ? 0 : std::sqrt(sum / static_cast<double>(count));
}

BundleAdjustmentReport bundle_adjust(SfmReconstruction& model,
                                     const BundleAdjustmentOptions& options) {
  if (!(options.loss_scale > 0)) throw InvalidArgument("loss_scale", "must be > 0 pixels");
  if (options.max_iterations == 0) throw InvalidArgument("max_iterations", "must be >= 1");
  for (const SfmCamera& c : model.cameras) validate_camera(c);
  const std::size_t num_images = model.images.size();
  std::vector<char> variable(num_images, 0), constant(num_images, 0);
  for (std::uint32_t i : options.images) {
    if (i >= num_images || !model.images[i].registered) {
      throw InvalidArgument("images", "image " + std::to_string(i) + " is not registered");
    }
    variable[i] = 1;
  }
  if (options.images.empty()) {
    for (std::size_t i = 0; i < num_images; ++i) variable[i] = model.images[i].registered;
  }
  for (std::uint32_t i : options.constant_images) {
    if (i < num_images) variable[i] = 0, constant[i] = 1;
  }
  for (const SfmImage& image : model.images) {
    if (image.camera >= model.cameras.size()) {
      throw InvalidArgument("images", "camera index out of range");
    }
  }

  BundleAdjustmentReport report;
  // Points seen by a variable image, and every valid observation of them.
  std::vector<std::uint32_t> points;
  for (std::size_t p = 0; p < model.points.size(); ++p) {
    for (const SfmObservation& o : model.points[p].track) {
      if (observation_valid(model, o) && variable[o.image]) {
        points.push_back(static_cast<std::uint32_t>(p));
        break;
      }
    }
  }
  std::vector<Eigen::Vector4d> quats(num_images);
  for (std::size_t i = 0; i < num_images; ++i) quats[i] = model.images[i].pose.rotation.coeffs();

  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  std::vector<char> in_problem(num_images, 0), camera_in(model.cameras.size(), 0),
      camera_variable(model.cameras.size(), 0);
  double initial_sum = 0;
  for (std::uint32_t p : points) {
    SfmPoint& point = model.points[p];
    for (const SfmObservation& o : point.track) {
      if (!observation_valid(model, o)) continue;
      SfmImage& image = model.images[o.image];
      ceres::LossFunction* loss = nullptr;
      if (options.loss == SfmLoss::Huber) loss = new ceres::HuberLoss(options.loss_scale);
      if (options.loss == SfmLoss::Cauchy) loss = new ceres::CauchyLoss(options.loss_scale);
      problem.AddResidualBlock(
          cost_for(model.cameras[image.camera].model, image.points[o.keypoint]), loss,
          quats[o.image].data(), image.pose.translation.data(),
          model.cameras[image.camera].params.data(), point.position.data());
      initial_sum += observation_error2(model, o, point.position);
      ++report.num_observations;
      if (!in_problem[o.image]) {
        in_problem[o.image] = 1;
        problem.SetManifold(quats[o.image].data(), new ceres::EigenQuaternionManifold);
        if (!variable[o.image]) constant[o.image] = 1;
      }
      camera_in[image.camera] = 1;
      if (variable[o.image]) camera_variable[image.camera] = 1;
    }
  }
  report.num_points = points.size();
  if (report.num_observations == 0) return report;
  report.initial_rms = std::sqrt(initial_sum / static_cast<double>(report.num_observations));

  std::size_t num_constant = 0;
  for (std::size_t i = 0; i < num_images; ++i) {
    if (!in_problem[i]) continue;
    ++report.num_images;
    if (constant[i]) {
      ++num_constant;
      problem.SetParameterBlockConstant(quats[i].data());
      problem.SetParameterBlockConstant(model.images[i].pose.translation.data());
    }
  }
  // Gauge (7 degrees of freedom) when the constant poses do not fix it.
  std::uint32_t first = options.gauge_first, second = options.gauge_second;
  for (std::uint32_t i = 0; i < num_images && (first == kInvalidId || second == kInvalidId); ++i) {
    if (!model.images[i].registered) continue;
    if (first == kInvalidId) {
      first = i;
    } else if (second == kInvalidId && i != first) {
      second = i;
    }
  }
  if (num_constant == 0 && first < num_images && in_problem[first]) {
    problem.SetParameterBlockConstant(quats[first].data());
    problem.SetParameterBlockConstant(model.images[first].pose.translation.data());
    num_constant = 1;
    constant[first] = 1;
  }
  if (num_constant == 1 && second < num_images && in_problem[second] && !constant[second]) {
    Eigen::Vector3d& t = model.images[second].pose.translation;
    int largest = 0;
    t.cwiseAbs().maxCoeff(&largest);
    problem.SetManifold(t.data(), new ceres::SubsetManifold(3, {largest}));
  }
  // Intrinsics: refined only for cameras of variable images, and only the entries asked for.
  for (std::size_t c = 0; c < model.cameras.size(); ++c) {
    if (!camera_in[c]) continue;
    SfmCamera& camera = model.cameras[c];
    std::vector<int> fixed;
    const auto add = [&](std::span<const int> idx, bool refine) {
      if (!refine) fixed.insert(fixed.end(), idx.begin(), idx.end());
    };
    const bool held = !camera_variable[c] ||
                      std::find(options.constant_cameras.begin(), options.constant_cameras.end(),
                                c) != options.constant_cameras.end();
    add(camera_focal_indices(camera.model), options.refine_focal && !held);
    add(camera_principal_point_indices(camera.model), options.refine_principal_point && !held);
    add(camera_distortion_indices(camera.model), options.refine_distortion && !held);
    std::sort(fixed.begin(), fixed.end());
    if (fixed.size() == camera.params.size()) {
      problem.SetParameterBlockConstant(camera.params.data());
    } else if (!fixed.empty()) {
      problem.SetManifold(camera.params.data(),
                          new ceres::SubsetManifold(static_cast<int>(camera.params.size()), fixed));
    }
  }

  ceres::Solver::Options solver;
  solver.linear_solver_type = report.num_images <= 64 ? ceres::DENSE_SCHUR : ceres::SPARSE_SCHUR;
  solver.minimizer_type = ceres::TRUST_REGION;
  solver.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver.max_num_iterations = static_cast<int>(options.max_iterations);
  solver.function_tolerance = options.function_tolerance;
  solver.gradient_tolerance = options.gradient_tolerance;
  solver.parameter_tolerance = options.parameter_tolerance;
  const std::size_t threads = options.num_threads == 0 ? thread_limit() : options.num_threads;
  solver.num_threads = static_cast<int>(std::max<std::size_t>(1, threads));
  solver.logging_type = ceres::SILENT;
  solver.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  report.iterations = summary.iterations.empty() ? 0 : summary.iterations.size() - 1;
  report.converged = summary.termination_type == ceres::CONVERGENCE;

  for (std::size_t i = 0; i < num_images; ++i) {
    if (in_problem[i]) model.images[i].pose.rotation.coeffs() = quats[i].normalized();
  }
  double final_sum = 0;
  for (std::uint32_t p : points) {
    SfmPoint& point = model.points[p];
    double sum = 0;
    std::size_t count = 0;
    for (const SfmObservation& o : point.track) {
      if (!observation_valid(model, o)) continue;
      const double e2 = observation_error2(model, o, point.position);
      final_sum += e2;
      sum += std::sqrt(e2);
      ++count;
    }
    point.error = count == 0 ? 0 : sum / static_cast<double>(count);
  }
  report.final_rms = std::sqrt(final_sum / static_cast<double>(report.num_observations));
  return report;
}

}  // namespace cloudforge
