// Integral-image normals: summed-area tables of the quantities each method averages, an edge map
// from depth changes, and a chessboard distance transform that places each pixel's window on its
// own side of every edge (shifted away from the edge rather than shrunk where it can be).
#include "cloudforge/features/integral_normals.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "core/fresh_array.hpp"
#include "features/feature_common.hpp"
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
    core::detail::assign_array(s, (w + 1) * (h + 1), std::array<double, N + 1>{});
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

// Pixel flags of the edge map.
constexpr std::uint8_t kSeed = 1;      // invalid, or on either side of a confirmed depth jump
constexpr std::uint8_t kDoubtful = 2;  // in an unconfirmed jump: left out of the window sums

// Edge map. A jump between 4-neighbours a and b (depths differing by more than factor times the
// nearer depth) is an edge when the next pair out (a's and b's other neighbours on that line)
// jumps too: a depth edge separates two surfaces, while noise on one pixel (or two) makes jumps
// that no disjoint pair repeats. Where the outer pair is missing (image border, invalid pixel)
// the inner jump counts alone.
std::vector<std::uint8_t> edge_map(const std::vector<Eigen::Vector3f>& P, std::size_t w,
                                   std::size_t h, float factor) {
  const std::size_t n = w * h;
  std::vector<float> depth(n);  // NaN for invalid pixels, so that no comparison with one holds
  parallel_for(n, 4096, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i)
      depth[i] = is_finite(P[i]) ? P[i].z() : std::numeric_limits<float>::quiet_NaN();
  });
  const float* z = depth.data();
  auto jumps = [z, factor](std::size_t a, std::size_t b) {
    return std::abs(z[a] - z[b]) > factor * std::min(std::abs(z[a]), std::abs(z[b]));
  };
  // The flag of the pair (i, i + step); `outer`: whether (i - step, i + 2 step) is in the image.
  auto pair_flag = [&](std::size_t i, std::size_t step, bool outer) -> std::uint8_t {
    if (!jumps(i, i + step)) return 0;
    if (!outer || std::isnan(z[i - step]) || std::isnan(z[i + 2 * step])) return kSeed;
    return jumps(i - step, i + 2 * step) ? kSeed : kDoubtful;
  };
  // Pass 1: the pairs to the right (bits 0-1) and below (bits 2-3) of every pixel.
  std::vector<std::uint8_t> pairs(n, 0);
  parallel_for(h, 8, [&](std::size_t yb, std::size_t ye) {
    for (std::size_t y = yb; y < ye; ++y) {
      const bool up_down = y > 0 && y + 2 < h;
      for (std::size_t x = 0; x < w; ++x) {
        const std::size_t i = y * w + x;
        std::uint8_t f = x + 1 < w ? pair_flag(i, 1, x > 0 && x + 2 < w) : 0;
        if (y + 1 < h) f |= static_cast<std::uint8_t>(pair_flag(i, w, up_down) << 2);
        pairs[i] = f;
      }
    }
  });
  // Pass 2: every pixel takes the flags of its 4 pairs.
  std::vector<std::uint8_t> flag(n);
  parallel_for(h, 8, [&](std::size_t yb, std::size_t ye) {
    for (std::size_t y = yb; y < ye; ++y) {
      for (std::size_t x = 0; x < w; ++x) {
        const std::size_t i = y * w + x;
        unsigned f = (pairs[i] & 3u) | (pairs[i] >> 2);
        if (x > 0) f |= pairs[i - 1] & 3u;
        if (y > 0) f |= pairs[i - w] >> 2;
        flag[i] = static_cast<std::uint8_t>(std::isnan(z[i]) ? kSeed : f);
      }
    }
  });
  return flag;
}

// Chessboard distance of every pixel to the nearest seed, the pixels just outside the image
// counting as seeds, capped at `cap`: the classic two passes, each row taking first its row
// before (vectorizable) and then its own pixels in order. So the square of half width r centred
// on c is inside the image and free of seeds exactly when dist[c] > r.
std::vector<std::uint16_t> chessboard_distance(const std::vector<std::uint8_t>& flag, std::size_t w,
                                               std::size_t h, std::uint16_t cap) {
  std::vector<std::uint16_t> d(w * h);
  if (d.empty()) return d;
  parallel_for(h, 16, [&](std::size_t yb, std::size_t ye) {
    for (std::size_t y = yb; y < ye; ++y) {
      const std::size_t to_edge_y = std::min<std::size_t>({y + 1, h - y, cap});
      for (std::size_t x = 0; x < w; ++x) {
        const std::size_t to_outside = std::min({to_edge_y, x + 1, w - x});
        d[y * w + x] = flag[y * w + x] & kSeed ? 0 : static_cast<std::uint16_t>(to_outside);
      }
    }
  });
  auto from_row = [&](std::uint16_t* row, const std::uint16_t* prev) {
    auto step = [](std::uint16_t a, std::uint16_t b) {
      return std::min(a, static_cast<std::uint16_t>(b + 1));
    };
    row[0] = step(row[0], std::min(prev[0], prev[std::min<std::size_t>(1, w - 1)]));
    for (std::size_t x = 1; x + 1 < w; ++x)
      row[x] = step(row[x], std::min({prev[x - 1], prev[x], prev[x + 1]}));
    if (w > 1) row[w - 1] = step(row[w - 1], std::min(prev[w - 2], prev[w - 1]));
  };
  for (std::size_t y = 0; y < h; ++y) {
    std::uint16_t* row = &d[y * w];
    if (y > 0) from_row(row, row - w);
    for (std::size_t x = 1; x < w; ++x)
      row[x] = std::min(row[x], static_cast<std::uint16_t>(row[x - 1] + 1));
  }
  for (std::size_t y = h; y-- > 0;) {
    std::uint16_t* row = &d[y * w];
    if (y + 1 < h) from_row(row, row + w);
    for (std::size_t x = w - 1; x-- > 0;)
      row[x] = std::min(row[x], static_cast<std::uint16_t>(row[x + 1] + 1));
  }
  return d;
}

struct Window {
  long x = 0, y = 0, half = 0;  // centre and half width (0: no window)
};

// The window of pixel (x, y): a square inside the image, free of seeds, holding the pixel. Centred
// with half width `half` where that fits; else moved along one of 8 directions by the least shift
// that can work (half + 1 - dist: exact beside a straight edge) or the most (the pixel on its
// side, for corners); else the largest smaller square placed so (binary search); else the
// centred square that fits.
Window pick_window(long x, long y, long half, const std::vector<std::uint16_t>& dist, long w,
                   long h) {
  static constexpr long kDir[8][2] = {{1, 0}, {-1, 0}, {0, 1},  {0, -1},
                                      {1, 1}, {-1, 1}, {1, -1}, {-1, -1}};
  auto d_at = [&](long px, long py) {
    return static_cast<long>(dist[static_cast<std::size_t>(py * w + px)]);
  };
  const long d = d_at(x, y);
  if (d > half) return {x, y, half};
  if (d == 0) return {x, y, 0};  // an edge pixel: every window holding it holds an edge pixel
  auto moved = [&](long r, Window& out) {  // a square of half width r >= d holding the pixel
    for (const long k : {r + 1 - d, r}) {
      for (const auto& u : kDir) {
        const long cx = x + k * u[0], cy = y + k * u[1];
        if (cx < 0 || cy < 0 || cx >= w || cy >= h || d_at(cx, cy) <= r) continue;
        out = {cx, cy, r};
        return true;
      }
    }
    return false;
  };
  Window best{x, y, d - 1};
  if (moved(half, best)) return best;
  for (long lo = d - 1, hi = half - 1; lo < hi;) {  // best has half width lo; hi + 1 fails
    const long mid = (lo + hi + 1) / 2;
    if (moved(mid, best)) {
      lo = mid;
    } else {
      hi = mid - 1;
    }
  }
  return best;
}

// Window normal from the covariance sums (PCA); false when too few or collinear points.
bool covariance_normal(const IntegralImage<9>& cov, const Window& q, Eigen::Vector3d& normal,
                       float& curvature) {
  const auto s = cov.sum(q.x - q.half, q.y - q.half, q.x + q.half, q.y + q.half);
  if (s[0] < 3) return false;
  const double c = s[0];
  const Eigen::Vector3d m(s[1] / c, s[2] / c, s[3] / c);
  Eigen::Matrix3d a;
  a << s[4] / c - m.x() * m.x(), s[5] / c - m.x() * m.y(), s[6] / c - m.x() * m.z(), 0,
      s[7] / c - m.y() * m.y(), s[8] / c - m.y() * m.z(), 0, 0, s[9] / c - m.z() * m.z();
  a(1, 0) = a(0, 1);
  a(2, 0) = a(0, 2);
  a(2, 1) = a(1, 2);
  const auto e = features::detail::symmetric_eigen(a);
  if (!(e.values(1) > 1e-10 * e.values(2))) return false;
  normal = e.vectors.col(0);
  const double sum = e.values.sum();
  curvature = static_cast<float>(sum > 0 ? e.values(0) / sum : 0.0);
  return true;
}

// Window normal as the cross product of its summed horizontal and vertical 3D gradients.
bool gradient_normal(const IntegralImage<6>& grad, const Window& q, Eigen::Vector3d& normal) {
  const auto s = grad.sum(q.x - q.half, q.y - q.half, q.x + q.half, q.y + q.half);
  if (s[0] < 1) return false;
  normal = Eigen::Vector3d(s[1], s[2], s[3]).cross(Eigen::Vector3d(s[4], s[5], s[6]));
  return true;
}

// Window normal from tangents between the mean points of sub-windows left/right and above/below
// the centre (half width half / 2, centred half / 2 + 1 pixels away on each side: inside the
// window). With `pixel` (AverageDepthChange) x and y come from the pixels at those offsets (the
// ray geometry) and only depth is averaged; pixel(x, y, out) -> bool valid.
template <typename Pixel>
bool tangent_normal(const IntegralImage<3>& mean, const Window& q, const Pixel* pixel,
                    Eigen::Vector3d& normal) {
  const long hh = std::max(1L, q.half / 2), off = std::max(1L, q.half - hh);
  auto window_mean = [&](long cx, long cy, Eigen::Vector3d& out) {
    const auto s = mean.sum(cx - hh + 1, cy - hh + 1, cx + hh - 1, cy + hh - 1);
    if (s[0] < 1) return false;
    out = Eigen::Vector3d(s[1], s[2], s[3]) / s[0];
    return true;
  };
  Eigen::Vector3d l, r, u, d;
  if (!window_mean(q.x - off, q.y, l) || !window_mean(q.x + off, q.y, r) ||
      !window_mean(q.x, q.y - off, u) || !window_mean(q.x, q.y + off, d)) {
    return false;
  }
  Eigen::Vector3d tu = r - l, tv = d - u;
  if (pixel) {
    Eigen::Vector3d pl, pr, pu, pd;
    if (!(*pixel)(q.x - off, q.y, pl) || !(*pixel)(q.x + off, q.y, pr) ||
        !(*pixel)(q.x, q.y - off, pu) || !(*pixel)(q.x, q.y + off, pd))
      return false;
    tu = Eigen::Vector3d(pr.x() - pl.x(), pr.y() - pl.y(), r.z() - l.z());
    tv = Eigen::Vector3d(pd.x() - pu.x(), pd.y() - pu.y(), d.z() - u.z());
  }
  normal = tu.cross(tv);
  return true;
}

// Throws InvalidArgument for an unorganized cloud or options out of range, before any work.
void check_input(const PointCloud& cloud, const IntegralNormalOptions& o) {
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
}

// The points in the sensor frame, where z is depth along the optical axis: the cloud's own array
// when it is not posed, else a transformed copy kept in `storage` (a copy only when needed).
const std::vector<Eigen::Vector3f>& sensor_frame_points(const PointCloud& cloud, bool posed,
                                                        std::vector<Eigen::Vector3f>& storage) {
  if (!posed) return cloud.points;
  const std::size_t n = cloud.points.size();
  const Eigen::Isometry3f to_sensor = cloud.sensor_pose.inverse();
  core::detail::allocate_array(storage, n);
  parallel_for(n, 4096, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) storage[i] = to_sensor * cloud.points[i];
  });
  return storage;
}

// The pixels' points relative to a reference point (the first finite one): coordinates near zero
// keep the sums' cancellation small.
struct LocalPoints {
  const std::vector<Eigen::Vector3f>& P;
  std::size_t w = 0;
  Eigen::Vector3d ref = Eigen::Vector3d::Zero();

  LocalPoints(const std::vector<Eigen::Vector3f>& points, std::size_t width) : P(points), w(width) {
    for (const Eigen::Vector3f& p : P) {
      if (is_finite(p)) {
        ref = p.cast<double>();
        break;
      }
    }
  }
  Eigen::Vector3d at(std::size_t x, std::size_t y) const {
    return (P[y * w + x].cast<double>() - ref).eval();
  }
};

// A valid pixel's point, for AverageDepthChange's tangents (x and y: the ray geometry).
struct ValidPixel {
  const LocalPoints& local;
  bool operator()(long px, long py, Eigen::Vector3d& out) const {
    const auto x = static_cast<std::size_t>(px), y = static_cast<std::size_t>(py);
    if (!is_finite(local.P[y * local.w + x])) return false;
    out = local.at(x, y);
    return true;
  }
};

// The summed-area tables of the quantities the methods average; only the method's own is built.
struct WindowSums {
  IntegralImage<9> cov;   // x y z xx xy xz yy yz zz
  IntegralImage<6> grad;  // horizontal gradient xyz, vertical gradient xyz
  IntegralImage<3> mean;  // xyz (z alone for AverageDepthChange)
};

// Builds the method's table. Pixels that enter the sums: valid ones not in a doubtful
// (unconfirmed) jump (flag 0).
void build_window_sums(IntegralNormalMethod method, const LocalPoints& local, std::size_t h,
                       const std::vector<std::uint8_t>& flag, WindowSums& sums) {
  const std::vector<Eigen::Vector3f>& P = local.P;
  const std::size_t w = local.w;
  auto summed = [&](std::size_t x, std::size_t y) { return flag[y * w + x] == 0; };
  switch (method) {
    case IntegralNormalMethod::CovarianceMatrix:
      sums.cov.build(w, h, [&](std::size_t x, std::size_t y, std::array<double, 9>& v) {
        if (!summed(x, y)) return false;
        const Eigen::Vector3d p = local.at(x, y);
        v = {p.x(),         p.y(),         p.z(),         p.x() * p.x(), p.x() * p.y(),
             p.x() * p.z(), p.y() * p.y(), p.y() * p.z(), p.z() * p.z()};
        return true;
      });
      break;
    case IntegralNormalMethod::Average3DGradient:
      sums.grad.build(w, h, [&](std::size_t x, std::size_t y, std::array<double, 6>& v) {
        // Both central differences must exist and stay on one side of any edge.
        if (x == 0 || y == 0 || x + 1 >= w || y + 1 >= h || flag[y * w + x]) return false;
        const std::size_t i = y * w + x;
        if (flag[i - 1] || flag[i + 1] || flag[i - w] || flag[i + w]) return false;
        const Eigen::Vector3d gx = (P[i + 1] - P[i - 1]).cast<double>();
        const Eigen::Vector3d gy = (P[i + w] - P[i - w]).cast<double>();
        v = {gx.x(), gx.y(), gx.z(), gy.x(), gy.y(), gy.z()};
        return true;
      });
      break;
    case IntegralNormalMethod::AverageDepthChange:
    case IntegralNormalMethod::Simple3DGradient:
      sums.mean.build(w, h, [&](std::size_t x, std::size_t y, std::array<double, 3>& v) {
        if (!summed(x, y)) return false;
        const Eigen::Vector3d p = local.at(x, y);
        v = {p.x(), p.y(), p.z()};
        return true;
      });
      break;
  }
}

// The viewpoint normals face, in the sensor frame (default: the sensor itself).
Eigen::Vector3f sensor_frame_viewpoint(const PointCloud& cloud, const IntegralNormalOptions& o) {
  if (!o.viewpoint) return Eigen::Vector3f::Zero();
  // a viewpoint in true coordinates (global shift), then into the sensor frame
  return cloud.sensor_pose.inverse() *
         Eigen::Vector3f((o.viewpoint->cast<double>() - cloud.origin).cast<float>());
}

// The (unnormalized) normal of window q by the method; false when the window cannot give one.
// `depth_pixel`: the pixels' points for AverageDepthChange, else null (one tangent_normal call
// site for both tangent methods, so it stays inlined in the pixel loop).
bool window_normal(IntegralNormalMethod method, const WindowSums& sums, const Window& q,
                   const ValidPixel* depth_pixel, Eigen::Vector3d& normal, float& curvature) {
  switch (method) {
    case IntegralNormalMethod::CovarianceMatrix:
      return covariance_normal(sums.cov, q, normal, curvature);
    case IntegralNormalMethod::Average3DGradient:
      return gradient_normal(sums.grad, q, normal);
    case IntegralNormalMethod::AverageDepthChange:
    case IntegralNormalMethod::Simple3DGradient:
      return tangent_normal(sums.mean, q, depth_pixel, normal);
  }
  return false;
}

// Every valid pixel's window (placed by the distance transform `dist`), its normal facing
// `viewpoint` and brought back to the cloud's frame; pixels without a window stay NaN.
void fill_pixel_normals(const PointCloud& cloud, const IntegralNormalOptions& o,
                        const LocalPoints& local, std::size_t h,
                        const std::vector<std::uint16_t>& dist, const WindowSums& sums,
                        const Eigen::Vector3f& viewpoint, bool posed, NormalsResult& r) {
  const std::vector<Eigen::Vector3f>& P = local.P;
  const std::size_t w = local.w;
  const ValidPixel pixel{local};
  const ValidPixel* depth_pixel =
      o.method == IntegralNormalMethod::AverageDepthChange ? &pixel : nullptr;
  parallel_for(h, 4, [&](std::size_t yb, std::size_t ye) {
    for (std::size_t y = yb; y < ye; ++y) {
      for (std::size_t x = 0; x < w; ++x) {
        const std::size_t i = y * w + x;
        if (!is_finite(P[i])) continue;
        float half = o.smoothing_size;
        if (o.depth_dependent_smoothing)
          half = std::clamp(o.smoothing_size * P[i].z() / o.depth_reference, 1.0f, 1000.0f);
        const Window q =
            pick_window(static_cast<long>(x), static_cast<long>(y), static_cast<long>(half), dist,
                        static_cast<long>(w), static_cast<long>(h));
        if (q.half < 1 || static_cast<float>(q.half) < o.min_smoothing_size) continue;
        Eigen::Vector3d normal;
        float curvature = std::numeric_limits<float>::quiet_NaN();
        const bool ok = window_normal(o.method, sums, q, depth_pixel, normal, curvature);
        const double len = ok ? normal.norm() : 0.0;
        if (!(len > 0) || !std::isfinite(len)) continue;
        Eigen::Vector3f nf = (normal / len).cast<float>();
        if ((viewpoint - P[i]).dot(nf) < 0) nf = -nf;
        r.normals[i] = posed ? Eigen::Vector3f(cloud.sensor_pose.linear() * nf) : nf;
        r.curvature[i] = curvature;
      }
    }
  });
}

// The result's counts: NaN points, and valid points left without a normal.
void count_invalid(const std::vector<Eigen::Vector3f>& P, NormalsResult& r) {
  for (std::size_t i = 0; i < P.size(); ++i) {
    if (!is_finite(P[i])) {
      ++r.non_finite;
    } else if (!r.normals[i].allFinite()) {
      ++r.degenerate;
    }
  }
  r.invalid = r.non_finite + r.degenerate;
}

}  // namespace

NormalsResult estimate_integral_normals(const PointCloud& cloud, const IntegralNormalOptions& o,
                                        const Progress& progress) {
  check_input(cloud, o);
  const std::size_t w = cloud.width, h = cloud.height, n = w * h;
  const bool posed = !cloud.sensor_pose.isApprox(Eigen::Isometry3f::Identity(), 0.0f);
  std::vector<Eigen::Vector3f> in_sensor;
  const std::vector<Eigen::Vector3f>& P = sensor_frame_points(cloud, posed, in_sensor);
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  NormalsResult r;
  core::detail::assign_array(r.normals, n, Eigen::Vector3f(Eigen::Vector3f::Constant(kNaN)));
  core::detail::assign_array(r.curvature, n, kNaN);

  // Where windows may go: the edges, and each pixel's distance to the nearest one.
  const std::vector<std::uint8_t> flag = edge_map(P, w, h, o.max_depth_change_factor);
  const float max_half = o.depth_dependent_smoothing ? 1000.0f : o.smoothing_size;
  const auto cap = static_cast<std::uint16_t>(std::min(1001.0f, max_half + 2));
  const std::vector<std::uint16_t> dist = chessboard_distance(flag, w, h, cap);
  progress.check_cancelled();
  progress.update(0.2, "integral normals");

  const LocalPoints local(P, w);
  WindowSums sums;
  build_window_sums(o.method, local, h, flag, sums);
  progress.check_cancelled();
  progress.update(0.6, "integral normals");

  fill_pixel_normals(cloud, o, local, h, dist, sums, sensor_frame_viewpoint(cloud, o), posed, r);
  count_invalid(P, r);
  progress.update(1.0, "integral normals");
  return r;
}

NormalsResult add_integral_normals(PointCloud& cloud, const IntegralNormalOptions& options,
                                   const Progress& progress) {
  NormalsResult r = estimate_integral_normals(cloud, options, progress);
  features::detail::store_normals(cloud, r);
  return r;
}

}  // namespace cloudforge
