#pragma once
// What every virtual scanner shares: option checks, the pixel -> ray mapping of a pinhole sensor
// and the simulated intensity, so the scene scanner and the mesh scanner agree pixel for pixel.
#include <cmath>
#include <cstddef>

#include <Eigen/Geometry>

#include "cloudforge/core/error.hpp"
#include "cloudforge/synth/range_scanner.hpp"
#include "synth/counter_random.hpp"

namespace cloudforge::synth::detail {

inline void check_scan_options(const RangeScanOptions& o) {
  if (o.width == 0 || o.height == 0) throw InvalidArgument("width/height", "must be > 0");
  if (!(o.horizontal_fov_deg > 0 && o.horizontal_fov_deg < 180)) {
    throw InvalidArgument("horizontal_fov_deg", "must be in (0, 180)");
  }
  if (!(o.noise_sigma >= 0)) throw InvalidArgument("noise_sigma", "must be >= 0");
  if (!(o.outlier_fraction >= 0 && o.outlier_fraction <= 1)) {
    throw InvalidArgument("outlier_fraction", "must be in [0, 1]");
  }
}

// The range a pixel reports for a true hit at `t`: Gaussian noise, or for outlier_fraction of the
// pixels a false return in [0.3, 1) * t. Depends on (seed, pixel) only.
inline double measured_range(const RangeScanOptions& o, std::size_t pixel, double t) {
  if (o.outlier_fraction > 0) {
    // Streams apart from the noise's: an outlier pixel is not also a large-noise pixel.
    const std::uint64_t bits = counter_bits(o.seed ^ 0x6f75746c69657273ull, pixel);
    if (unit_uniform(bits) < o.outlier_fraction) return t * (0.3 + 0.7 * unit_uniform(mix(bits)));
  }
  return t + o.noise_sigma * gaussian(o.seed, pixel);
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
