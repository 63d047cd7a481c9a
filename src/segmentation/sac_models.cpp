#include "segmentation/sac_models.hpp"

#include <algorithm>
#include <cmath>

namespace cloudforge::segmentation::detail {

std::size_t sample_size(SacModel model) {
  switch (model) {
    case SacModel::Line:
    case SacModel::Cylinder:
      return 2;
    case SacModel::Plane:
    case SacModel::PerpendicularPlane:
    case SacModel::ParallelPlane:
    case SacModel::Circle3D:
    case SacModel::Cone:
      return 3;
    case SacModel::Sphere:
      return 4;
  }
  return 3;
}

std::size_t coefficient_count(SacModel model) {
  switch (model) {
    case SacModel::Plane:
    case SacModel::PerpendicularPlane:
    case SacModel::ParallelPlane:
    case SacModel::Sphere:
      return 4;
    case SacModel::Line:
      return 6;
    case SacModel::Circle3D:
    case SacModel::Cylinder:
    case SacModel::Cone:
      return 7;
  }
  return 4;
}

bool needs_normals(SacModel model) {
  return model == SacModel::Cylinder || model == SacModel::Cone;
}

bool radius_allowed(const ModelSpec& spec, double radius) {
  return std::isfinite(radius) && radius > 0 && radius >= spec.min_radius &&
         radius <= spec.max_radius;
}

bool plane_normal_allowed(const ModelSpec& spec, const Eigen::Vector3d& normal) {
  const double c = std::min(1.0, std::abs(normal.dot(spec.axis)));
  switch (spec.type) {
    case SacModel::PerpendicularPlane:
      return std::acos(c) <= spec.max_axis_angle;
    case SacModel::ParallelPlane:
      return M_PI / 2 - std::acos(c) <= spec.max_axis_angle;
    default:
      return true;
  }
}

namespace {

enum class Family { Planar, Round, Axial };

Family family_of(SacModel model) {
  switch (model) {
    case SacModel::Circle3D:
    case SacModel::Sphere:
      return Family::Round;
    case SacModel::Cylinder:
    case SacModel::Cone:
      return Family::Axial;
    default:
      return Family::Planar;
  }
}

}  // namespace

std::optional<Coefficients> fit_sample(const ModelSpec& spec, const SacPoints& points,
                                       std::span<const std::size_t> sample) {
  switch (family_of(spec.type)) {
    case Family::Round:
      return fit_sample_round(spec, points, sample);
    case Family::Axial:
      return fit_sample_axial(spec, points, sample);
    default:
      return fit_sample_planar(spec, points, sample);
  }
}

std::optional<Coefficients> fit_least_squares(const ModelSpec& spec, const SacPoints& points,
                                              std::span<const std::size_t> members,
                                              const Coefficients& start) {
  if (members.size() < sample_size(spec.type)) return std::nullopt;
  switch (family_of(spec.type)) {
    case Family::Round:
      return refit_round(spec, points, members, start);
    case Family::Axial:
      return refit_axial(spec, points, members, start);
    default:
      return refit_planar(spec, points, members, start);
  }
}

void distances(const ModelSpec& spec, const Coefficients& model, const SacPoints& points,
               std::size_t begin, std::size_t end, float* out) {
  switch (family_of(spec.type)) {
    case Family::Round:
      return distances_round(spec, model, points, begin, end, out);
    case Family::Axial:
      return distances_axial(spec, model, points, begin, end, out);
    default:
      return distances_planar(spec, model, points, begin, end, out);
  }
}

}  // namespace cloudforge::segmentation::detail
