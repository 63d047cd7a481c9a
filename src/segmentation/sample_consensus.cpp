#include "cloudforge/segmentation/sample_consensus.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "cloudforge/core/error.hpp"
#include "segmentation/sample_consensus_engine.hpp"

namespace cloudforge {
namespace {

namespace sd = segmentation::detail;

constexpr double kDegree = M_PI / 180;

std::string model_name(SacModel model) {
  return std::string(name_of<SacModel>(kSacModelNames, model));
}

void check_options(const SacOptions& o) {
  if (!(o.distance_threshold > 0) || !std::isfinite(o.distance_threshold)) {
    throw InvalidArgument("distance_threshold", "must be a finite distance > 0 metres");
  }
  if (o.max_iterations == 0) throw InvalidArgument("max_iterations", "must be > 0");
  if (!(o.confidence > 0 && o.confidence < 1)) {
    throw InvalidArgument("confidence", "must be in (0, 1)");
  }
  const bool constrained =
      o.model == SacModel::PerpendicularPlane || o.model == SacModel::ParallelPlane;
  if (constrained && (!o.axis.allFinite() || !(o.axis.norm() > 0))) {
    throw InvalidArgument("axis", "must be a finite, nonzero vector");
  }
  if (constrained && !(o.max_axis_angle_deg > 0 && o.max_axis_angle_deg <= 90)) {
    throw InvalidArgument("max_axis_angle_deg", "must be in (0, 90] degrees");
  }
  if (!(o.normal_distance_weight >= 0 && o.normal_distance_weight <= 1)) {
    throw InvalidArgument("normal_distance_weight", "must be in [0, 1]");
  }
  if (!(o.min_radius >= 0) || !std::isfinite(o.min_radius)) {
    throw InvalidArgument("min_radius", "must be a finite distance >= 0 metres");
  }
  if (!(o.max_radius > o.min_radius)) {
    throw InvalidArgument("max_radius", "must be > min_radius (infinity allowed)");
  }
  if (!(o.min_half_angle_deg >= 0 && o.min_half_angle_deg < 90)) {
    throw InvalidArgument("min_half_angle_deg", "must be in [0, 90) degrees");
  }
  if (!(o.max_half_angle_deg > o.min_half_angle_deg && o.max_half_angle_deg <= 90)) {
    throw InvalidArgument("max_half_angle_deg", "must be in (min_half_angle_deg, 90] degrees");
  }
  // Each local optimisation scores every inner draw on all points: a bound keeps it a step.
  if (o.lo_iterations == 0 || o.lo_iterations > 10000) {
    throw InvalidArgument("lo_iterations", "must be in [1, 10000]");
  }
}

sd::ModelSpec spec_of(const SacOptions& o, bool with_normals) {
  sd::ModelSpec s;
  s.type = o.model;
  s.axis = o.axis.cast<double>().normalized();
  s.max_axis_angle = o.max_axis_angle_deg * kDegree;
  // Lines and circles have no surface normal to compare with (PCL has no normal variant).
  const bool angular = o.model != SacModel::Line && o.model != SacModel::Circle3D;
  s.normal_weight = with_normals && o.use_normals && angular ? o.normal_distance_weight : 0;
  s.min_radius = o.min_radius;
  s.max_radius = o.max_radius;
  s.min_half_angle = o.min_half_angle_deg * kDegree;
  s.max_half_angle = o.max_half_angle_deg * kDegree;
  return s;
}

// The finite points of `indices` (their normals, unit length, when the model uses them).
sd::SacPoints gather(const PointCloud& cloud, std::span<const std::size_t> indices,
                     bool with_normals) {
  sd::SacPoints p;
  for (std::size_t i : indices) {
    const Eigen::Vector3f& q = cloud.points[i];
    if (!q.allFinite()) continue;
    p.x.push_back(q.x());
    p.y.push_back(q.y());
    p.z.push_back(q.z());
    p.original.push_back(i);
    if (!with_normals) continue;
    const Eigen::Vector3f n = cloud.normals[i].normalized();
    p.nx.push_back(n.x());
    p.ny.push_back(n.y());
    p.nz.push_back(n.z());
  }
  return p;
}

}  // namespace

SacResult estimate_sample_consensus_on(const PointCloud& cloud,
                                       std::span<const std::size_t> indices,
                                       const SacOptions& options, const Progress& progress) {
  check_options(options);
  const std::string name = model_name(options.model);
  if (cloud.points.empty()) throw InvalidArgument("cloud", "is empty");
  for (std::size_t i : indices) {
    if (i >= cloud.points.size()) {
      throw InvalidArgument("indices", "holds " + std::to_string(i) + ", past the cloud's " +
                                           std::to_string(cloud.points.size()) + " points");
    }
  }
  const bool has_normals = cloud.normals.size() == cloud.points.size();
  const bool required = sd::needs_normals(options.model);
  if ((required || options.use_normals) && !has_normals) {
    throw InvalidArgument("normals", std::string("the ") + name + " model" +
                                         (required ? "" : " with use_normals") +
                                         " needs per-point normals: compute them first "
                                         "(stage features.normals)");
  }
  const sd::SacPoints points = gather(cloud, indices, required || options.use_normals);
  const std::size_t m = sd::sample_size(options.model);
  if (points.size() < m) {
    throw InvalidArgument("cloud", "has " + std::to_string(points.size()) + " finite points; a " +
                                       name + " needs at least " + std::to_string(m));
  }
  const sd::ModelSpec spec = spec_of(options, has_normals);
  sd::EngineResult found = sd::run_sample_consensus(points, spec, options, progress);

  SacResult r;
  r.model = options.model;
  r.iterations = found.iterations;
  r.converged = found.converged;
  r.note = std::move(found.note);
  if (!found.model) return r;
  r.coefficients.assign(found.model->begin(),
                        found.model->begin() + static_cast<long>(sd::coefficient_count(r.model)));
  r.inliers.reserve(found.inliers.size());
  for (std::size_t i : found.inliers) r.inliers.push_back(points.original[i]);
  std::sort(r.inliers.begin(), r.inliers.end());
  r.inlier_count = r.inliers.size();
  return r;
}

SacResult estimate_sample_consensus(const PointCloud& cloud, const SacOptions& options,
                                    const Progress& progress) {
  std::vector<std::size_t> all(cloud.points.size());
  std::iota(all.begin(), all.end(), std::size_t{0});
  return estimate_sample_consensus_on(cloud, all, options, progress);
}

MultiModelResult extract_models(const PointCloud& cloud, const MultiModelOptions& options,
                                const Progress& progress) {
  check_options(options.sac);
  if (options.min_inliers == 0) throw InvalidArgument("min_inliers", "must be > 0");
  if (options.max_models == 0) throw InvalidArgument("max_models", "must be > 0");
  if (cloud.points.empty()) throw InvalidArgument("cloud", "is empty");
  MultiModelResult out;
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    if (cloud.points[i].allFinite()) out.remaining.push_back(i);
  }
  const std::size_t m = sd::sample_size(options.sac.model);
  while (out.models.size() < options.max_models && out.remaining.size() >= m &&
         out.remaining.size() >= options.min_inliers) {
    SacOptions sac = options.sac;
    sac.seed = options.sac.seed + out.models.size();
    const double done = static_cast<double>(out.models.size());
    const double all = static_cast<double>(options.max_models);
    SacResult r = estimate_sample_consensus_on(cloud, out.remaining, sac,
                                               progress.part(done / all, (done + 1) / all));
    if (r.inlier_count < options.min_inliers) break;
    std::vector<std::size_t> rest;
    std::set_difference(out.remaining.begin(), out.remaining.end(), r.inliers.begin(),
                        r.inliers.end(), std::back_inserter(rest));
    out.remaining = std::move(rest);
    out.models.push_back(std::move(r));
  }
  return out;
}

}  // namespace cloudforge
