#include <cmath>
#include <limits>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/filters/organized_depth.hpp"
#include "filters/organized_depth_common.hpp"

namespace cloudforge {
namespace filters::detail {

SensorFrame::SensorFrame(const Eigen::Isometry3f& sensor_pose)
    : pose_(sensor_pose.cast<double>()),
      origin_(pose_.translation()),
      axis_(pose_.linear().col(2)),
      identity_(sensor_pose.matrix() == Eigen::Matrix4f::Identity()) {}

SensorFrame SensorFrame::of(const PointCloud& cloud) {
  const SensorFrame posed(cloud.sensor_pose);
  if (posed.identity_) return posed;
  std::size_t in_front_posed = 0, in_front_raw = 0, seen = 0;
  const std::size_t step = std::max<std::size_t>(1, cloud.size() / 4096);
  for (std::size_t i = 0; i < cloud.size(); i += step) {
    const Eigen::Vector3f& p = cloud.points[i];
    if (!p.allFinite()) continue;
    ++seen;
    in_front_posed += posed.depth(p) > 0;
    in_front_raw += p.z() > 0;
  }
  if (2 * in_front_posed < seen && 2 * in_front_raw > seen) {
    return SensorFrame(Eigen::Isometry3f::Identity());
  }
  return posed;
}

void require_organized(const PointCloud& cloud) {
  if (!cloud.is_organized()) {
    throw InvalidArgument("cloud", "organized depth filters need an organized cloud (height > 1)");
  }
  cloud.validate();
}

std::vector<double> pixel_depths(const PointCloud& cloud, const SensorFrame& frame) {
  std::vector<double> z(cloud.size());
  parallel_for(cloud.size(), 1 << 14, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const double d = is_finite(cloud.points[i]) ? frame.depth(cloud.points[i]) : 0.0;
      z[i] = d > 0 ? d : std::numeric_limits<double>::quiet_NaN();
    }
  });
  return z;
}

}  // namespace filters::detail

namespace {

struct LineSums {
  double n = 0, a = 0, aa = 0, u = 0, au = 0;  // count, sum x/z, sum (x/z)^2, sum u, sum u x/z
  LineSums& operator+=(const LineSums& o) {
    n += o.n, a += o.a, aa += o.aa, u += o.u, au += o.au;
    return *this;
  }
};

struct BothSums {
  LineSums x, y;
};

// Least-squares slope and intercept of pixel = slope * ratio + intercept.
bool fit_line(const LineSums& s, double& slope, double& intercept) {
  const double det = s.n * s.aa - s.a * s.a;
  if (!(s.n >= 2) || !(det > 0)) return false;
  slope = (s.n * s.au - s.a * s.u) / det;
  intercept = (s.u - slope * s.a) / s.n;
  return std::isfinite(slope) && std::isfinite(intercept);
}

}  // namespace

PinholeIntrinsics estimate_pinhole_intrinsics(const PointCloud& cloud) {
  filters::detail::require_organized(cloud);
  const filters::detail::SensorFrame frame = filters::detail::SensorFrame::of(cloud);
  const std::size_t width = cloud.width;
  const BothSums sums = parallel_reduce(
      cloud.size(), 1 << 14, BothSums{},
      [&](std::size_t lo, std::size_t hi) {
        BothSums s;
        for (std::size_t i = lo; i < hi; ++i) {
          if (!is_finite(cloud.points[i])) continue;
          const Eigen::Vector3d q = frame.to_sensor(cloud.points[i]);
          if (!(q.z() > 0)) continue;
          const double u = double(i % width), v = double(i / width);
          const double a = q.x() / q.z(), b = q.y() / q.z();
          s.x += LineSums{1, a, a * a, u, a * u};
          s.y += LineSums{1, b, b * b, v, b * v};
        }
        return s;
      },
      [](BothSums acc, const BothSums& p) {
        acc.x += p.x;
        acc.y += p.y;
        return acc;
      });
  PinholeIntrinsics k;
  k.width = cloud.width;
  k.height = cloud.height;
  if (!fit_line(sums.x, k.fx, k.cx) || !fit_line(sums.y, k.fy, k.cy) || !(k.fx > 0) ||
      !(k.fy > 0)) {
    throw InvalidArgument("intrinsics",
                          "cannot be estimated from this cloud's valid points; pass them in");
  }
  return k;
}

}  // namespace cloudforge
