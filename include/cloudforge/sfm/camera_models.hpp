#pragma once
// COLMAP's camera models (reconstruction.hpp lists them and their parameter order): projection of
// a camera-frame point to a pixel, templated so Ceres' automatic differentiation (ceres::Jet) can
// run through it, and the inverse (pixel to normalized ray, undistortion by Newton iterations).
// Normalized coordinates are (x/z, y/z) of the camera-frame point; pixels follow COLMAP's
// convention (the top-left pixel's centre at (0.5, 0.5)), so cx = width / 2 for a centred camera.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

#include <Eigen/Core>

#include "cloudforge/sfm/reconstruction.hpp"

namespace cloudforge {

// The number of parameters of a model (3, 4, 4, 5, 8).
constexpr std::size_t camera_num_params(CameraModel model) {
  switch (model) {
    case CameraModel::SimplePinhole:
      return 3;
    case CameraModel::Pinhole:
      return 4;
    case CameraModel::SimpleRadial:
      return 4;
    case CameraModel::Radial:
      return 5;
    case CameraModel::OpenCV:
      return 8;
  }
  return 0;
}

// Which entries of params are focal lengths, the principal point and distortion coefficients
// (what bundle adjustment holds constant or refines).
std::span<const int> camera_focal_indices(CameraModel model);
std::span<const int> camera_principal_point_indices(CameraModel model);
std::span<const int> camera_distortion_indices(CameraModel model);

// Distortion then scaling: normalized (u, v) to pixel (x, y). params in the model's order.
template <typename T>
void camera_normalized_to_pixel(CameraModel model, const T* params, const T& u, const T& v, T& x,
                                T& y) {
  switch (model) {
    case CameraModel::SimplePinhole:
      x = params[0] * u + params[1];
      y = params[0] * v + params[2];
      return;
    case CameraModel::Pinhole:
      x = params[0] * u + params[2];
      y = params[1] * v + params[3];
      return;
    case CameraModel::SimpleRadial: {
      const T radial = params[3] * (u * u + v * v);
      x = params[0] * (u + u * radial) + params[1];
      y = params[0] * (v + v * radial) + params[2];
      return;
    }
    case CameraModel::Radial: {
      const T r2 = u * u + v * v;
      const T radial = params[3] * r2 + params[4] * r2 * r2;
      x = params[0] * (u + u * radial) + params[1];
      y = params[0] * (v + v * radial) + params[2];
      return;
    }
    case CameraModel::OpenCV: {
      const T uu = u * u, vv = v * v, uv = u * v, r2 = uu + vv;
      const T radial = params[4] * r2 + params[5] * r2 * r2;
      const T du = u * radial + T(2) * params[6] * uv + params[7] * (r2 + T(2) * uu);
      const T dv = v * radial + T(2) * params[7] * uv + params[6] * (r2 + T(2) * vv);
      x = params[0] * (u + du) + params[2];
      y = params[1] * (v + dv) + params[3];
      return;
    }
  }
  x = u;
  y = v;
}

// A camera-frame point (x, y, z), z > 0 in front, to its pixel. The caller checks the depth.
template <typename T>
void camera_project(CameraModel model, const T* params, const T* point, T* pixel) {
  const T u = point[0] / point[2];
  const T v = point[1] / point[2];
  camera_normalized_to_pixel(model, params, u, v, pixel[0], pixel[1]);
}

inline Eigen::Vector2d camera_project(const SfmCamera& camera, const Eigen::Vector3d& point) {
  Eigen::Vector2d pixel;
  camera_project(camera.model, camera.params.data(), point.data(), pixel.data());
  return pixel;
}

// Pixel to normalized (u, v): undoes scaling, then distortion by Gauss-Newton on the forward
// model (at most 100 iterations, stops at 1e-12 in normalized units). Exact for pinhole models.
inline Eigen::Vector2d camera_pixel_to_normalized(const SfmCamera& camera,
                                                  const Eigen::Vector2d& pixel) {
  const double* p = camera.params.data();
  const bool one_focal = camera.model == CameraModel::SimplePinhole ||
                         camera.model == CameraModel::SimpleRadial ||
                         camera.model == CameraModel::Radial;
  const double fx = p[0], fy = one_focal ? p[0] : p[1];
  const double cx = one_focal ? p[1] : p[2], cy = one_focal ? p[2] : p[3];
  const Eigen::Vector2d target((pixel.x() - cx) / fx, (pixel.y() - cy) / fy);
  if (camera.model == CameraModel::SimplePinhole || camera.model == CameraModel::Pinhole) {
    return target;
  }
  // Distortion-only forward model on normalized coordinates: focal 1, principal point 0.
  std::array<double, 8> unit{};
  for (std::size_t i = 0; i < camera.params.size() && i < unit.size(); ++i) unit[i] = p[i];
  if (one_focal) {
    unit[0] = 1;
    unit[1] = unit[2] = 0;
  } else {
    unit[0] = unit[1] = 1;
    unit[2] = unit[3] = 0;
  }
  const auto distort = [&](const Eigen::Vector2d& q) {
    Eigen::Vector2d d;
    camera_normalized_to_pixel(camera.model, unit.data(), q.x(), q.y(), d.x(), d.y());
    return d;
  };
  Eigen::Vector2d q = target;
  constexpr double kStep = 1e-7;
  for (int it = 0; it < 100; ++it) {
    const Eigen::Vector2d r = distort(q) - target;
    Eigen::Matrix2d jac;
    jac.col(0) = (distort(q + Eigen::Vector2d(kStep, 0)) - distort(q - Eigen::Vector2d(kStep, 0))) /
                 (2 * kStep);
    jac.col(1) = (distort(q + Eigen::Vector2d(0, kStep)) - distort(q - Eigen::Vector2d(0, kStep))) /
                 (2 * kStep);
    const Eigen::Vector2d step = jac.partialPivLu().solve(r);
    if (!step.allFinite()) break;
    q -= step;
    if (step.squaredNorm() < 1e-24) break;
  }
  return q;
}

// The unit ray (camera frame) through a pixel.
inline Eigen::Vector3d camera_pixel_to_ray(const SfmCamera& camera, const Eigen::Vector2d& pixel) {
  const Eigen::Vector2d q = camera_pixel_to_normalized(camera, pixel);
  return Eigen::Vector3d(q.x(), q.y(), 1).normalized();
}

// Focal lengths (fx, fy; equal for single-focal models) and principal point, pixels.
inline Eigen::Vector2d camera_focal(const SfmCamera& camera) {
  const auto idx = camera_focal_indices(camera.model);
  const double fx = camera.params[static_cast<std::size_t>(idx[0])];
  return {fx, idx.size() > 1 ? camera.params[static_cast<std::size_t>(idx[1])] : fx};
}
inline double camera_mean_focal(const SfmCamera& camera) {
  const Eigen::Vector2d f = camera_focal(camera);
  return 0.5 * (f.x() + f.y());
}
inline Eigen::Vector2d camera_principal_point(const SfmCamera& camera) {
  const auto idx = camera_principal_point_indices(camera.model);
  return {camera.params[static_cast<std::size_t>(idx[0])],
          camera.params[static_cast<std::size_t>(idx[1])]};
}

// A camera from a focal-length guess: focal `focal` (pixels) in every focal entry, the principal
// point at (width / 2, height / 2), distortion 0. InvalidArgument for focal <= 0 or a zero size.
SfmCamera make_camera(CameraModel model, double focal, std::uint32_t width, std::uint32_t height);

// InvalidArgument (option "camera") unless params has the model's count, every entry is finite,
// focal lengths are > 0 and width, height are > 0.
void validate_camera(const SfmCamera& camera);

// Whether refined intrinsics are still believable (COLMAP's "bogus camera" test): focal lengths
// within [min_ratio, max_ratio] times max(width, height), the principal point inside the image and
// every distortion coefficient's magnitude at most max_distortion.
bool camera_plausible(const SfmCamera& camera, double min_focal_ratio = 0.1,
                      double max_focal_ratio = 10, double max_distortion = 1);

}  // namespace cloudforge
