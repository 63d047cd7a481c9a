#include "cloudforge/sfm/camera_models.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "cloudforge/core/error.hpp"

namespace cloudforge {
namespace {

constexpr int kOne[] = {0};
constexpr int kTwo01[] = {0, 1};
constexpr int kTwo12[] = {1, 2};
constexpr int kTwo23[] = {2, 3};
constexpr int kK3[] = {3};
constexpr int kK34[] = {3, 4};
constexpr int kK4567[] = {4, 5, 6, 7};

bool one_focal(CameraModel model) {
  return model == CameraModel::SimplePinhole || model == CameraModel::SimpleRadial ||
         model == CameraModel::Radial;
}

}  // namespace

std::span<const int> camera_focal_indices(CameraModel model) {
  if (one_focal(model)) return kOne;
  return kTwo01;
}

std::span<const int> camera_principal_point_indices(CameraModel model) {
  if (one_focal(model)) return kTwo12;
  return kTwo23;
}

std::span<const int> camera_distortion_indices(CameraModel model) {
  switch (model) {
    case CameraModel::SimplePinhole:
    case CameraModel::Pinhole:
      return {};
    case CameraModel::SimpleRadial:
      return kK3;
    case CameraModel::Radial:
      return kK34;
    case CameraModel::OpenCV:
      return kK4567;
  }
  return {};
}

SfmCamera make_camera(CameraModel model, double focal, std::uint32_t width, std::uint32_t height) {
  if (!(focal > 0) || !std::isfinite(focal)) {
    throw InvalidArgument("focal",
                          "must be a finite focal length > 0 pixels, got " + std::to_string(focal));
  }
  if (width == 0 || height == 0) {
    throw InvalidArgument("camera", "width and height must be > 0 pixels");
  }
  SfmCamera camera;
  camera.model = model;
  camera.width = width;
  camera.height = height;
  camera.params.assign(camera_num_params(model), 0.0);
  for (int i : camera_focal_indices(model)) camera.params[static_cast<std::size_t>(i)] = focal;
  const auto pp = camera_principal_point_indices(model);
  camera.params[static_cast<std::size_t>(pp[0])] = 0.5 * width;
  camera.params[static_cast<std::size_t>(pp[1])] = 0.5 * height;
  return camera;
}

void validate_camera(const SfmCamera& camera) {
  const std::size_t n = camera_num_params(camera.model);
  if (n == 0) throw InvalidArgument("camera", "unknown camera model");
  if (camera.params.size() != n) {
    throw InvalidArgument("camera", "model needs " + std::to_string(n) + " parameters, got " +
                                        std::to_string(camera.params.size()));
  }
  for (double p : camera.params) {
    if (!std::isfinite(p)) throw InvalidArgument("camera", "parameters must be finite");
  }
  for (int i : camera_focal_indices(camera.model)) {
    if (!(camera.params[static_cast<std::size_t>(i)] > 0)) {
      throw InvalidArgument("camera", "focal length must be > 0 pixels");
    }
  }
  if (camera.width == 0 || camera.height == 0) {
    throw InvalidArgument("camera", "width and height must be > 0 pixels");
  }
}

bool camera_plausible(const SfmCamera& camera, double min_focal_ratio, double max_focal_ratio,
                      double max_distortion) {
  const double side = std::max(camera.width, camera.height);
  for (int i : camera_focal_indices(camera.model)) {
    const double f = camera.params[static_cast<std::size_t>(i)];
    if (!(f >= min_focal_ratio * side && f <= max_focal_ratio * side)) return false;
  }
  const Eigen::Vector2d pp = camera_principal_point(camera);
  if (!(pp.x() >= 0 && pp.x() <= camera.width && pp.y() >= 0 && pp.y() <= camera.height)) {
    return false;
  }
  for (int i : camera_distortion_indices(camera.model)) {
    if (!(std::abs(camera.params[static_cast<std::size_t>(i)]) <= max_distortion)) return false;
  }
  return true;
}

}  // namespace cloudforge
