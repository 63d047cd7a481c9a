// The normal equations of one RGB-D odometry iteration: projective pairs, point-to-plane and
// intensity residuals, robust weights.
#include "rgbd/odometry_system.hpp"

#include <array>
#include <cmath>
#include <numbers>

#include "cloudforge/core/parallel.hpp"

namespace cloudforge::detail {
namespace {

constexpr std::size_t kRowsPerChunk = 8;  // fixed, so the sums never depend on the threads

// The upper triangle of J^T W J (21), J^T W r (6), then count and the two squared sums.
struct Partial {
  std::array<double, 21> h{};
  std::array<double, 6> b{};
  std::size_t count = 0;
  double geometric_squared = 0, photometric_squared = 0;

  void add(const double j[6], double r, double w) {
    int k = 0;
    for (int a = 0; a < 6; ++a) {
      const double wja = w * j[a];
      for (int c = a; c < 6; ++c) h[k++] += wja * j[c];
      b[a] += wja * r;
    }
  }
  Partial& operator+=(const Partial& o) {
    for (int k = 0; k < 21; ++k) h[k] += o.h[k];
    for (int k = 0; k < 6; ++k) b[k] += o.b[k];
    count += o.count;
    geometric_squared += o.geometric_squared;
    photometric_squared += o.photometric_squared;
    return *this;
  }
};

double kernel_weight(OdometryKernel kernel, double r, double scale) {
  const double u = std::abs(r) / scale;
  switch (kernel) {
    case OdometryKernel::None:
      return 1;
    case OdometryKernel::Huber:
      return u <= 1 ? 1 : 1 / u;
    case OdometryKernel::Tukey:
      return u < 1 ? (1 - u * u) * (1 - u * u) : 0;
  }
  return 1;
}

// [q x a, a]: the derivative of a . (exp(step) q) at step 0.
void jacobian(const Eigen::Vector3d& q, const Eigen::Vector3d& a, double j[6]) {
  const Eigen::Vector3d c = q.cross(a);
  j[0] = c.x(), j[1] = c.y(), j[2] = c.z(), j[3] = a.x(), j[4] = a.y(), j[5] = a.z();
}

Partial accumulate_rows(const RgbdPyramidLevel& source, const RgbdPyramidLevel& target,
                        const Eigen::Matrix3d& r, const Eigen::Vector3d& t,
                        const AssociationParams& params, std::size_t row_begin,
                        std::size_t row_end) {
  Partial out;
  const PinholeIntrinsics& k = target.intrinsics;
  const std::size_t sw = source.intrinsics.width;
  const long tw = long(k.width), th = long(k.height);
  const bool photometric = params.photometric_weight > 0;
  const bool normal_test = params.min_normal_cos >= -1;
  for (std::size_t v = row_begin; v < row_end; ++v) {
    for (std::size_t u = 0; u < sw; ++u) {
      const std::size_t i = v * sw + u;
      const Eigen::Vector3f& ps = source.points[i];
      if (!std::isfinite(ps.z())) continue;
      const Eigen::Vector3d q = r * ps.cast<double>() + t;
      if (!(q.z() > 0)) continue;
      const double inv_z = 1 / q.z();
      const double uf = k.fx * q.x() * inv_z + k.cx, vf = k.fy * q.y() * inv_z + k.cy;
      const double ur = std::floor(uf + 0.5), vr = std::floor(vf + 0.5);
      if (!(ur >= 0 && vr >= 0 && ur < double(tw) && vr < double(th))) continue;
      const std::size_t j = std::size_t(vr) * std::size_t(tw) + std::size_t(ur);
      const Eigen::Vector3f& pt = target.points[j];
      const Eigen::Vector3f& nt = target.normals[j];
      if (!std::isfinite(pt.z()) || !std::isfinite(nt.x())) continue;
      const Eigen::Vector3d d = q - pt.cast<double>();
      if (!(d.squaredNorm() <= params.max_distance_squared)) continue;
      const Eigen::Vector3d n = nt.cast<double>();
      if (normal_test) {
        const Eigen::Vector3f& ns = source.normals[i];
        if (!std::isfinite(ns.x()) || (r * ns.cast<double>()).dot(n) < params.min_normal_cos) {
          continue;
        }
      }
      const double rg = n.dot(d);
      double jg[6];
      jacobian(q, n, jg);
      out.add(jg, rg, kernel_weight(params.kernel, rg, params.geometric_scale));
      ++out.count;
      out.geometric_squared += rg * rg;
      if (!photometric) continue;
      // Bilinear intensity and gradient where all four neighbours are inside the image.
      const double u0 = std::floor(uf), v0 = std::floor(vf);
      if (!(u0 >= 0 && v0 >= 0 && u0 + 1 < double(tw) && v0 + 1 < double(th))) continue;
      const double au = uf - u0, av = vf - v0;
      const std::size_t c = std::size_t(v0) * std::size_t(tw) + std::size_t(u0);
      const std::size_t corner[4] = {c, c + 1, c + std::size_t(tw), c + std::size_t(tw) + 1};
      const double wt[4] = {(1 - au) * (1 - av), au * (1 - av), (1 - au) * av, au * av};
      double it = 0, gu = 0, gv = 0;
      for (int m = 0; m < 4; ++m) {
        it += wt[m] * target.intensity[corner[m]];
        gu += wt[m] * target.gradient_u[corner[m]];
        gv += wt[m] * target.gradient_v[corner[m]];
      }
      const double rp = it - source.intensity[i];
      // d(I_t o project)/dq: the image gradient through the pinhole's derivative.
      const Eigen::Vector3d a(k.fx * gu * inv_z, k.fy * gv * inv_z,
                              -(k.fx * gu * q.x() + k.fy * gv * q.y()) * inv_z * inv_z);
      double jp[6];
      jacobian(q, a, jp);
      out.add(
          jp, rp,
          params.photometric_weight * kernel_weight(params.kernel, rp, params.photometric_scale));
      out.photometric_squared += rp * rp;
    }
  }
  return out;
}

}  // namespace

AssociationParams association_params(const OdometryOptions& o) {
  AssociationParams p;
  p.max_distance_squared = o.max_distance * o.max_distance;
  p.min_normal_cos = o.max_normal_angle_deg >= 180
                         ? -2
                         : std::cos(o.max_normal_angle_deg * std::numbers::pi / 180);
  p.photometric_weight = o.photometric_weight;
  p.kernel = o.kernel;
  p.geometric_scale = o.geometric_kernel_scale;
  p.photometric_scale = o.photometric_kernel_scale;
  return p;
}

NormalEquations accumulate(const RgbdPyramidLevel& source, const RgbdPyramidLevel& target,
                           const Eigen::Isometry3d& t, const AssociationParams& params) {
  const Eigen::Matrix3d r = t.linear();
  const Eigen::Vector3d tr = t.translation();
  const Partial sum = parallel_reduce(
      std::size_t(source.intrinsics.height), kRowsPerChunk, Partial{},
      [&](std::size_t begin, std::size_t end) {
        return accumulate_rows(source, target, r, tr, params, begin, end);
      },
      [](Partial a, const Partial& b) { return a += b; });
  NormalEquations eq;
  int k = 0;
  for (int a = 0; a < 6; ++a) {
    for (int c = a; c < 6; ++c) eq.h(a, c) = eq.h(c, a) = sum.h[k++];
    eq.b(a) = sum.b[a];
  }
  eq.count = sum.count;
  eq.geometric_squared = sum.geometric_squared;
  eq.photometric_squared = sum.photometric_squared;
  return eq;
}

double mean_depth(const RgbdPyramidLevel& level) {
  double sum = 0;
  std::size_t n = 0;
  for (const Eigen::Vector3f& p : level.points) {
    if (!std::isfinite(p.z())) continue;
    sum += p.z();
    ++n;
  }
  return n > 0 ? sum / double(n) : 1;
}

}  // namespace cloudforge::detail
