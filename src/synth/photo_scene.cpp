// Ray casting of axis-aligned textured boxes; the texture is a function of the 3D hit point.
#include "cloudforge/synth/photo_scene.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/core/split_mix.hpp"

namespace cloudforge {
namespace {

struct Box {
  Eigen::Vector3d lo, hi;
};

// Floor, back wall, and three boxes of different sizes at different depths.
const std::array<Box, 5> kBoxes = {{
    {{-8, -6, -0.1}, {8, 6, 0}},         // floor
    {{-8, 4, 0}, {8, 4.3, 6}},           // back wall
    {{-2.5, 0.5, 0}, {-1.0, 2.0, 1.5}},  // boxes
    {{0.5, -0.5, 0}, {1.5, 0.5, 1.0}},
    {{2.0, 1.5, 0}, {3.5, 2.5, 2.5}},
}};

// Hash of a lattice point and a seed to [0, 1).
double lattice(std::int64_t x, std::int64_t y, std::int64_t z, std::uint64_t seed) {
  std::uint64_t h = seed;
  for (std::int64_t v : {x, y, z}) h = SplitMix64(h ^ static_cast<std::uint64_t>(v)).next();
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

double smooth(double t) {
  return t * t * (3 - 2 * t);
}

double value_noise(const Eigen::Vector3d& p, std::uint64_t seed) {
  const Eigen::Vector3d f = p.array().floor();
  const Eigen::Vector3d t = p - f;
  const auto x = static_cast<std::int64_t>(f.x()), y = static_cast<std::int64_t>(f.y()),
             z = static_cast<std::int64_t>(f.z());
  const double sx = smooth(t.x()), sy = smooth(t.y()), sz = smooth(t.z());
  double v = 0;
  for (int c = 0; c < 8; ++c) {
    const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
    const double w = (dx ? sx : 1 - sx) * (dy ? sy : 1 - sy) * (dz ? sz : 1 - sz);
    v += w * lattice(x + dx, y + dy, z + dz, seed);
  }
  return v;
}

// Octaves from 1 to 16 cycles per metre, so detail stays above a few pixels at 5-12 m.
std::array<double, 3> albedo(const Eigen::Vector3d& p, std::uint64_t seed) {
  std::array<double, 3> rgb{};
  for (int c = 0; c < 3; ++c) {
    double amplitude = 0.5, sum = 0, norm = 0;
    for (int octave = 0; octave < 5; ++octave) {
      const double frequency = std::ldexp(1.0, octave);
      sum += amplitude * value_noise(p * frequency, seed * 7919 + c * 31 + octave);
      norm += amplitude;
      amplitude *= 0.6;
    }
    rgb[c] = std::clamp((sum / norm - 0.5) * 2.2 + 0.5, 0.0, 1.0);
  }
  return rgb;
}

// Nearest hit of the ray o + t d (t > 0) with any box, or infinity.
double cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double best = std::numeric_limits<double>::infinity();
  for (const Box& b : kBoxes) {
    double t0 = 0, t1 = best;
    bool hit = true;
    for (int k = 0; k < 3 && hit; ++k) {
      const double inv = 1.0 / d[k];
      double a = (b.lo[k] - o[k]) * inv, c = (b.hi[k] - o[k]) * inv;
      if (a > c) std::swap(a, c);
      t0 = std::max(t0, a);
      t1 = std::min(t1, c);
      hit = t0 <= t1;
    }
    if (hit && t0 > 1e-9) best = t0;
  }
  return best;
}

}  // namespace

PinholeIntrinsics photo_scene_intrinsics(const PhotoSceneOptions& o) {
  PinholeIntrinsics k;
  k.width = o.width;
  k.height = o.height;
  k.fx = k.fy = o.focal;
  k.cx = o.width / 2.0;
  k.cy = o.height / 2.0;
  return k;
}

std::vector<Eigen::Isometry3d> photo_scene_world_to_camera(const PhotoSceneOptions& o) {
  if (o.views == 0) throw InvalidArgument("views", "must be at least 1");
  const Eigen::Vector3d target(0.5, 1.5, 1.2);
  std::vector<Eigen::Isometry3d> out;
  for (std::size_t i = 0; i < o.views; ++i) {
    const double f = o.views == 1 ? 0.5 : static_cast<double>(i) / static_cast<double>(o.views - 1);
    const double a = (f - 0.5) * o.arc_deg * M_PI / 180.0;
    const Eigen::Vector3d centre = target + Eigen::Vector3d(9 * std::sin(a), -9 * std::cos(a), 0.4);
    const Eigen::Vector3d z = (target - centre).normalized();
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
    const Eigen::Vector3d y = z.cross(x);
    Eigen::Matrix3d r;
    r << x.transpose(), y.transpose(), z.transpose();
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = r;
    t.translation() = -r * centre;
    out.push_back(t);
  }
  return out;
}

Image render_photo_scene(const PhotoSceneOptions& o, const Eigen::Isometry3d& world_to_camera) {
  Image image = Image::make(o.width, o.height, 3, PixelType::UInt8);
  const Eigen::Matrix3d to_world = world_to_camera.linear().transpose();
  const Eigen::Vector3d origin = -(to_world * world_to_camera.translation());
  const double cx = o.width / 2.0, cy = o.height / 2.0;
  parallel_for(o.height, 8, [&](std::size_t b, std::size_t e) {
    for (std::size_t y = b; y < e; ++y) {
      for (std::uint32_t x = 0; x < o.width; ++x) {
        std::array<double, 3> sum{};
        for (int s = 0; s < 4; ++s) {
          const double u = x + 0.25 + 0.5 * (s & 1),
                       v = static_cast<double>(y) + 0.25 + 0.5 * (s >> 1);
          const Eigen::Vector3d d =
              (to_world * Eigen::Vector3d((u - cx) / o.focal, (v - cy) / o.focal, 1)).normalized();
          const double t = cast(origin, d);
          const std::array<double, 3> c = std::isfinite(t) ? albedo(origin + t * d, o.seed)
                                                           : std::array<double, 3>{0.5, 0.5, 0.5};
          for (int k = 0; k < 3; ++k) sum[k] += c[k] / 4;
        }
        for (std::uint32_t k = 0; k < 3; ++k) {
          image.at<std::uint8_t>(x, static_cast<std::uint32_t>(y), k) =
              static_cast<std::uint8_t>(std::lround(sum[k] * 255));
        }
      }
    }
  });
  return image;
}

}  // namespace cloudforge
