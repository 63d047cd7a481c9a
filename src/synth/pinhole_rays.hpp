#pragma once
// What every virtual scanner shares: option checks, the pixel -> ray mapping of a pinhole sensor
// and the simulated intensity, so the scene scanner and the mesh scanner agree pixel for pixel.
#include <cmath>
#include <cstddef>

#include <Eigen/Geometry>

#include "cloudforge/core/error.hpp"
#include "cloudforge/synth/range_scanner.hpp"

namespace cloudforge::synth::detail {

inline void check_scan_options(const RangeScanOptions& o) {
  if (o.width == 0 || o.height == 0) throw InvalidArgument("width/height", "must be > 0");
  if (!(o.horizontal_fov_deg > 0 && o.horizontal_fov_deg < 180)) {
    throw InvalidArgument("horizontal_fov_deg", "must be in (0, 180)");
  }
  if (!(o.noise_sigma >= 0)) throw InvalidArgument("noise_sigma", "must be >= 0");
}

// Unit world-space ray directions of an options' pixels (square pixels, principal point centred).
class PinholeRays {
 public:
  explicit PinholeRays(const RangeScanOptions& o)
      : f_(0.5 * o.width / std::tan(0.5 * o.horizontal_fov_deg * M_PI / 180.0)),
        cx_(0.5 * (o.width - 1)),
        cy_(0.5 * (o.height - 1)),
        rotation_(o.sensor_to_world.linear()),
        origin_(o.sensor_to_world.translation()) {}

  const Eigen::Vector3d& origin() const { return origin_; }
  Eigen::Vector3d direction(std::size_t u, std::size_t v) const {
    const Eigen::Vector3d dir_sensor((static_cast<double>(u) - cx_) / f_,
                                     (static_cast<double>(v) - cy_) / f_, 1.0);
    return (rotation_ * dir_sensor).normalized();
  }

 private:
  double f_, cx_, cy_;
  Eigen::Matrix3d rotation_;
  Eigen::Vector3d origin_;
};

// Simulated return strength: Lambertian in the incidence angle, falling with range (sensor units).
inline float scan_intensity(double cos_incidence, double range) {
  return static_cast<float>(1000.0 * cos_incidence / (1.0 + 0.1 * range * range));
}

}  // namespace cloudforge::synth::detail
