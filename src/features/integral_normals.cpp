// Integral-image normals: summed-area tables of the quantities each method averages, an edge map
// from depth changes and a chessboard distance transform bounding each pixel's window.
#include "cloudforge/features/integral_normals.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "core/fresh_array.hpp"
#include "features/pca.hpp"

namespace cloudforge {
namespace {

// Summed-area table of N doubles per pixel plus a valid-pixel count, (w + 1) x (h + 1).
template <int N>
struct IntegralImage {
  std::size_t w = 0, h = 0;
  std::vector<std::array<double, N + 1>> s;  // [0] counts valid pixels

  template <typename Value>  // value(x, y, out) -> bool valid
  void build(std::size_t width, std::size_t height, Value value) {
    w = width;
    h = height;
    detail::assign_array(s, (w + 1) * (h + 1), std::array<double, N + 1>{});
    parallel_for(h, 8, [&](std::size_t b, std::size_t e) {
      std::array<double, N> v;
      for (std::size_t y = b; y < e; ++y) {
        std::array<double, N + 1> run{};
        for (std::size_t x = 0; x < w; ++x) {
          if (value(x, y, v)) {
            run[0] += 1;
            for (int i = 0; i < N; ++i) run[i + 1] += v[i];
          }
          s[(y + 1) * (w + 1) + x + 1] = run;
        }
      }
    });
    parallel_for(w + 1, 16, [&](std::size_t b, std::size_t e) {
      for (std::size_t y = 1; y <= h; ++y) {
        for (std::size_t x = b; x < e; ++x) {
          auto& cur = s[y * (w + 1) + x];
          const auto& up = s[(y - 1) * (w + 1) + x];
          for (int i = 0; i <= N; ++i) cur[i] += up[i];
        }
      }
    });
  }
  // Sum over the pixels x in [x0, x1], y in [y0, y1] (clipped to the image).
  std::array<double, N + 1> sum(long x0, long y0, long x1, long y1) const {
    const long W = static_cast<long>(w), H = static_cast<long>(h);
    x0 = std::max(x0, 0L);
    y0 = std::max(y0, 0L);
    x1 = std::min(x1, W - 1);
    y1 = std::min(y1, H - 1);
    std::array<double, N + 1> r{};
    if (x0 > x1 || y0 > y1) return r;
    auto at = [&](long x, long y) -> const std::array<double, N + 1>& {
      return s[static_cast<std::size_t>(y) * (w + 1) + static_cast<std::size_t>(x)];
    };
    const auto &a = at(x1 + 1, y1 + 1), &b = at(x0, y1 + 1), &c = at(x1 + 1, y0), &d = at(x0, y0);
    for (int i = 0; i <= N; ++i) r[i] = (a[i] - b[i]) - (c[i] - d[i]);
    return r;
  }
};

// Chessboard distance of every pixel to the nearest seed (two passes), capped at `cap`.
std::vector<std::uint16_t> chessboard_distance(const std::vector<std::uint8_t>& seed, std::size_t w,
                                               std::size_t h, std::uint16_t cap) {
  std::vector<std::uint16_t> d(w * h);
  for (std::size_t i = 0; i < w * h; ++i) d[i] = seed[i] ? 0 : cap;
  auto relax = [&](std::size_t i, std::size_t j) {
    d[i] = std::min<std::uint16_t>(d[i], static_cast<std::uint16_t>(std::min<int>(d[j] + 1, cap)));
  };
  for (std::size_t y = 0; y < h; ++y) {
    for (std::size_t x = 0; x < w; ++x) {
      const std::size_t i = y * w + x;
      if (x > 0) relax(i, i - 1);
      if (y > 0) {
        relax(i, i - w);
        if (x > 0) relax(i, i - w - 1);
        if (x + 1 < w) relax(i, i - w + 1);
      }
    }
  }
  for (std::size_t y = h; y-- > 0;) {
    for (std::size_t x = w; x-- > 0;) {
      const std::size_t i = y * w + x;
      if (x + 1 < w) relax(i, i + 1);
      if (y + 1 < h) {
        relax(i, i + w);
        if (x + 1 < w) relax(i, i + w + 1);
        if (x > 0) relax(i, i + w - 1);
      }
    }
  }
  return d;
}

}  // namespace

NormalsResult estimate_integral_normals(const PointCloud& cloud, const IntegralNormalOptions& o,
                                        const Progress& progress) {
  if (!cloud.is_organized())
    throw InvalidArgument("cloud", "integral-image normals need an organized cloud");
  cloud.validate();
  if (!(o.smoothing_size >= 1 && o.smoothing_size <= 1000)) {
    throw InvalidArgument("smoothing_size", "must be in [1, 1000] pixels");
  }
  if (!(o.min_smoothing_size >= 1 && o.min_smoothing_size <= o.smoothing_size)) {
    throw InvalidArgument("min_smoothing_size", "must be in [1, smoothing_size] pixels");
  }
  if (!(o.max_depth_change_factor > 0) || !std::isfinite(o.max_depth_change_factor)) {
    throw InvalidArgument("max_depth_change_factor", "must be positive");
  }
  if (!(o.depth_reference > 0) || !std::isfinite(o.depth_reference)) {
    throw InvalidArgument("depth_reference", "must be positive metres");
  }
  const std::size_t w = cloud.width, h = cloud.height, n = w * h;
  // Work in the sensor frame, where z is depth along the optical axis (a copy only when needed).
  const bool posed = !cloud.sensor_pose.isApprox(Eigen::Isometry3f::Identity(), 0.0f);
  std::vector<Eigen::Vector3f> in_sensor;
  if (posed) {
    const Eigen::Isometry3f to_sensor = cloud.sensor_pose.inverse();
    detail::allocate_array(in_sensor, n);
    parallel_for(n, 4096, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) in_sensor[i] = to_sensor * cloud.points[i];
    });
  }
  const std::vector<Eigen::Vector3f>& P = posed ? in_sensor : cloud.points;
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  NormalsResult r;
  detail::assign_array(r.normals, n, Eigen::Vector3f(Eigen::Vector3f::Constant(kNaN)));
  detail::assign_array(r.curvature, n, kNaN);

  // Edges: invalid pixels and both pixels of every 4-neighbour pair with a large depth change.
  std::vector<std::uint8_t> seed(n, 0);
  for (std::size_t i = 0; i < n; ++i) seed[i] = is_finite(P[i]) ? 0 : 1;
  auto jump = [&](std::size_t a, std::size_t b) {
    if (!is_finite(P[a]) || !is_finite(P[b])) return false;
    const float za = P[a].z(), zb = P[b].z();
    return std::abs(za - zb) > o.max_depth_change_factor * std::min(std::abs(za), std::abs(zb));
  };
  for (std::size_t y = 0; y < h; ++y) {
    for (std::size_t x = 0; x < w; ++x) {
      const std::size_t i = y * w + x;
      if (x + 1 < w && jump(i, i + 1)) seed[i] = seed[i + 1] = 1;
      if (y + 1 < h && jump(i, i + w)) seed[i] = seed[i + w] = 1;
    }
  }
  const float max_half = o.depth_dependent_smoothing ? 1000.0f : o.smoothing_size;
  const auto cap = static_cast<std::uint16_t>(std::min(1001.0f, max_half + 2));
  const std::vector<std::uint16_t> dist = chessboard_distance(seed, w, h, cap);
  progress.check_cancelled();
  progress.update(0.2, "integral normals");

  // Coordinates relative to a reference point keep the sums' cancellation small.
  Eigen::Vector3d ref = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    if (is_finite(P[i])) {
      ref = P[i].cast<double>();
      break;
    }
  }
  auto local = [&](std::size_t x, std::size_t y) {
    return (P[y * w + x].cast<double>() - ref).eval();
  };
  auto valid_at = [&](std::size_t x, std::size_t y) { return is_finite(P[y * w + x]); };

  IntegralImage<9> cov;   // x y z xx xy xz yy yz zz
  IntegralImage<6> grad;  // horizontal gradient xyz, vertical gradient xyz
  IntegralImage<3> mean;  // xyz (z alone for AverageDepthChange)
  switch (o.method) {
    case IntegralNormalMethod::CovarianceMatrix:
      cov.build(w, h, [&](std::size_t x, std::size_t y, std::array<double, 9>& v) {
        if (!valid_at(x, y)) return false;
        const Eigen::Vector3d p = local(x, y);
        v = {p.x(),         p.y(),         p.z(),         p.x() * p.x(), p.x() * p.y(),
             p.x() * p.z(), p.y() * p.y(), p.y() * p.z(), p.z() * p.z()};
        return true;
      });
      break;
    case IntegralNormalMethod::Average3DGradient:
      grad.build(w, h, [&](std::size_t x, std::size_t y, std::array<double, 6>& v) {
        // Both central differences must exist and stay on one side of any edge.
        if (x == 0 || y == 0 || x + 1 >= w || y + 1 >= h || seed[y * w + x]) return false;
        const std::size_t i = y * w + x;
        if (seed[i - 1] || seed[i + 1] || seed[i - w] || seed[i + w]) return false;
        const Eigen::Vector3d gx = (P[i + 1] - P[i - 1]).cast<double>();
        const Eigen::Vector3d gy = (P[i + w] - P[i - w]).cast<double>();
        v = {gx.x(), gx.y(), gx.z(), gy.x(), gy.y(), gy.z()};
        return true;
      });
      break;
    case IntegralNormalMethod::AverageDepthChange:
    case IntegralNormalMethod::Simple3DGradient:
      mean.build(w, h, [&](std::size_t x, std::size_t y, std::array<double, 3>& v) {
        if (!valid_at(x, y)) return false;
        const Eigen::Vector3d p = local(x, y);
        v = {p.x(), p.y(), p.z()};
        return true;
      });
      break;
  }
  progress.check_cancelled();
  progress.update(0.6, "integral normals");
  const Eigen::Vector3f viewpoint =
      o.viewpoint ? Eigen::Vector3f(cloud.sensor_pose.inverse() * *o.viewpoint)
                  : Eigen::Vector3f::Zero();  // the sensor, in its frame

  parallel_for(h, 4, [&](std::size_t yb, std::size_t ye) {
    for (std::size_t y = yb; y < ye; ++y) {
      for (std::size_t x = 0; x < w; ++x) {
        const std::size_t i = y * w + x;
        if (!is_finite(P[i])) continue;
        float half = o.smoothing_size;
        if (o.depth_dependent_smoothing)
          half = std::clamp(o.smoothing_size * P[i].z() / o.depth_reference, 1.0f, 1000.0f);
        long rad = static_cast<long>(std::min(half, static_cast<float>(dist[i]) - 1.0f));
        const long X = static_cast<long>(x), Y = static_cast<long>(y);
        if (o.method == IntegralNormalMethod::AverageDepthChange) {
          // A window clipped by the image border has its mean depth off its centre pixel.
          rad = std::min({rad, X, Y, static_cast<long>(w) - 1 - X, static_cast<long>(h) - 1 - Y});
        }
        if (rad < 1 || static_cast<float>(rad) < o.min_smoothing_size) continue;
        Eigen::Vector3d normal = Eigen::Vector3d::Zero();
        switch (o.method) {
          case IntegralNormalMethod::CovarianceMatrix: {
            const auto s = cov.sum(X - rad, Y - rad, X + rad, Y + rad);
            if (s[0] < 3) break;
            const double c = s[0];
            const Eigen::Vector3d m(s[1] / c, s[2] / c, s[3] / c);
            Eigen::Matrix3d a;
            a << s[4] / c - m.x() * m.x(), s[5] / c - m.x() * m.y(), s[6] / c - m.x() * m.z(), 0,
                s[7] / c - m.y() * m.y(), s[8] / c - m.y() * m.z(), 0, 0, s[9] / c - m.z() * m.z();
            a(1, 0) = a(0, 1);
            a(2, 0) = a(0, 2);
            a(2, 1) = a(1, 2);
            const auto e = features_detail::symmetric_eigen(a);
            if (!(e.values(1) > 1e-10 * e.values(2))) break;
            normal = e.vectors.col(0);
            const double sum = e.values.sum();
            r.curvature[i] = static_cast<float>(sum > 0 ? e.values(0) / sum : 0.0);
            break;
          }
          case IntegralNormalMethod::Average3DGradient: {
            const auto s = grad.sum(X - rad, Y - rad, X + rad, Y + rad);
            if (s[0] < 1) break;
            const Eigen::Vector3d gx(s[1], s[2], s[3]), gy(s[4], s[5], s[6]);
            normal = gx.cross(gy);
            break;
          }
          case IntegralNormalMethod::AverageDepthChange:
          case IntegralNormalMethod::Simple3DGradient: {
            // Sub-windows of half width rad / 2 centred rad / 2 + 1 pixels away on each side:
            // they stay inside the pixel's own window, so inside the edge-free region.
            const long hh = std::max(1L, rad / 2), off = std::max(1L, rad - hh);
            auto window_mean = [&](long cx, long cy, Eigen::Vector3d& out) {
              const auto s = mean.sum(cx - hh + 1, cy - hh + 1, cx + hh - 1, cy + hh - 1);
              if (s[0] < 1) return false;
              out = Eigen::Vector3d(s[1], s[2], s[3]) / s[0];
              return true;
            };
            Eigen::Vector3d l, rr, u, d;
            if (!window_mean(X - off, Y, l) || !window_mean(X + off, Y, rr) ||
                !window_mean(X, Y - off, u) || !window_mean(X, Y + off, d)) {
              break;
            }
            Eigen::Vector3d tu = rr - l, tv = d - u;
            if (o.method == IntegralNormalMethod::AverageDepthChange) {
              // x and y from the pixels themselves (the ray geometry), only depth averaged.
              auto pix = [&](long px, long py, Eigen::Vector3d& out) {
                if (px < 0 || py < 0 || px >= static_cast<long>(w) || py >= static_cast<long>(h))
                  return false;
                if (!valid_at(static_cast<std::size_t>(px), static_cast<std::size_t>(py)))
                  return false;
                out = local(static_cast<std::size_t>(px), static_cast<std::size_t>(py));
                return true;
              };
              Eigen::Vector3d pl, pr, pu, pd;
              if (!pix(X - off, Y, pl) || !pix(X + off, Y, pr) || !pix(X, Y - off, pu) ||
                  !pix(X, Y + off, pd))
                break;
              tu = Eigen::Vector3d(pr.x() - pl.x(), pr.y() - pl.y(), rr.z() - l.z());
              tv = Eigen::Vector3d(pd.x() - pu.x(), pd.y() - pu.y(), d.z() - u.z());
            }
            normal = tu.cross(tv);
            break;
          }
        }
        const double len = normal.norm();
        if (!(len > 0) || !std::isfinite(len)) {
          r.curvature[i] = kNaN;
          continue;
        }
        Eigen::Vector3f nf = (normal / len).cast<float>();
        if ((viewpoint - P[i]).dot(nf) < 0) nf = -nf;
        r.normals[i] = posed ? Eigen::Vector3f(cloud.sensor_pose.linear() * nf) : nf;
      }
    }
  });
  for (std::size_t i = 0; i < n; ++i) {
    if (!is_finite(P[i])) {
      ++r.non_finite;
    } else if (!r.normals[i].allFinite()) {
      ++r.degenerate;
    }
  }
  r.invalid = r.non_finite + r.degenerate;
  progress.update(1.0, "integral normals");
  return r;
}

}  // namespace cloudforge
