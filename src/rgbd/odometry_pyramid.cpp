// The coarse-to-fine pyramid of RGB-D odometry: points, normals, intensity and its gradient.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/rgbd/intrinsics.hpp"
#include "cloudforge/rgbd/odometry.hpp"

namespace cloudforge {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr std::size_t kMinLevelSide = 8;  // pixels: coarser levels carry too little to track

// A level under construction: the depth it came from travels with it.
struct Level {
  RgbdPyramidLevel out;
  std::vector<float> depth;
};

void check_frame(const RgbdFrame& frame) {
  const PinholeIntrinsics& k = frame.intrinsics;
  check_intrinsics(k, k.width, k.height, "frame.intrinsics");
  const std::size_t n = std::size_t(k.width) * k.height;
  if (frame.depth.size() != n) {
    throw InvalidArgument("frame.depth", "has " + std::to_string(frame.depth.size()) +
                                             " values, the intrinsics' size " + std::to_string(n));
  }
  if (!frame.intensity.empty() && frame.intensity.size() != n) {
    throw InvalidArgument("frame.intensity", "must be empty or one value per pixel");
  }
  if (!frame.normals.empty() && frame.normals.size() != n) {
    throw InvalidArgument("frame.normals", "must be empty or one normal per pixel");
  }
}

void unproject_points(Level& level) {
  const PinholeIntrinsics& k = level.out.intrinsics;
  const std::size_t w = k.width, h = k.height;
  level.out.points.resize(w * h);
  parallel_for(h, 8, [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = begin; v < end; ++v) {
      for (std::size_t u = 0; u < w; ++u) {
        const float z = level.depth[v * w + u];
        level.out.points[v * w + u] = std::isfinite(z)
                                          ? Eigen::Vector3f(float((double(u) - k.cx) * z / k.fx),
                                                            float((double(v) - k.cy) * z / k.fy), z)
                                          : Eigen::Vector3f::Constant(kNaN);
      }
    }
  });
}

// Central differences of the points; NaN where a 4-neighbour is invalid or steps in depth by
// more than max(tolerance, 4 pixel footprints) (a slope steeper than ~76 degrees is an edge).
void estimate_normals(Level& level, double tolerance) {
  const PinholeIntrinsics& k = level.out.intrinsics;
  const std::size_t w = k.width, h = k.height;
  const auto& p = level.out.points;
  level.out.normals.assign(w * h, Eigen::Vector3f::Constant(kNaN));
  const double footprint = 4.0 / std::min(k.fx, k.fy);
  parallel_for(h, 8, [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = std::max<std::size_t>(begin, 1); v < std::min(end, h - 1); ++v) {
      for (std::size_t u = 1; u + 1 < w; ++u) {
        const std::size_t i = v * w + u;
        const float z = p[i].z();
        if (!std::isfinite(z)) continue;
        const float step = float(std::max(tolerance, footprint * z));
        const std::size_t around[4] = {i - 1, i + 1, i - w, i + w};
        bool ok = true;
        for (std::size_t j : around) ok = ok && std::abs(p[j].z() - z) <= step;  // NaN fails
        if (!ok) continue;
        const Eigen::Vector3f n = (p[i + 1] - p[i - 1]).cross(p[i + w] - p[i - w]);
        const float length = n.norm();
        if (!(length > 0)) continue;
        level.out.normals[i] = (n.dot(p[i]) > 0 ? -n : n) / length;  // facing the camera
      }
    }
  });
}

// Sobel / 8: intensity change per pixel; 0 on the border.
void intensity_gradients(RgbdPyramidLevel& level) {
  if (level.intensity.empty()) return;
  const std::size_t w = level.intensity.size() / level.intrinsics.height;
  const std::size_t h = level.intrinsics.height;
  const auto& I = level.intensity;
  level.gradient_u.assign(w * h, 0.0f);
  level.gradient_v.assign(w * h, 0.0f);
  parallel_for(h, 8, [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = std::max<std::size_t>(begin, 1); v < std::min(end, h - 1); ++v) {
      for (std::size_t u = 1; u + 1 < w; ++u) {
        const std::size_t i = v * w + u;
        level.gradient_u[i] = (I[i - w + 1] + 2 * I[i + 1] + I[i + w + 1] - I[i - w - 1] -
                               2 * I[i - 1] - I[i + w - 1]) /
                              8;
        level.gradient_v[i] = (I[i + w - 1] + 2 * I[i + w] + I[i + w + 1] - I[i - w - 1] -
                               2 * I[i - w] - I[i - w + 1]) /
                              8;
      }
    }
  });
}

// Half the size: each coarse pixel from its 2 x 2 block, centred between the fine centres.
Level downsample(const Level& fine, double tolerance, bool average_normals) {
  const PinholeIntrinsics& fk = fine.out.intrinsics;
  const std::size_t fw = fk.width;
  Level coarse;
  PinholeIntrinsics& k = coarse.out.intrinsics;
  k = fk;
  k.width = fk.width / 2;
  k.height = fk.height / 2;
  k.fx = fk.fx / 2;
  k.fy = fk.fy / 2;
  k.cx = (fk.cx - 0.5) / 2;
  k.cy = (fk.cy - 0.5) / 2;
  const std::size_t w = k.width, h = k.height;
  coarse.depth.resize(w * h);
  const bool with_intensity = !fine.out.intensity.empty();
  if (with_intensity) coarse.out.intensity.resize(w * h);
  if (average_normals) coarse.out.normals.resize(w * h);
  parallel_for(h, 8, [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = begin; v < end; ++v) {
      for (std::size_t u = 0; u < w; ++u) {
        const std::size_t block[4] = {2 * v * fw + 2 * u, 2 * v * fw + 2 * u + 1,
                                      (2 * v + 1) * fw + 2 * u, (2 * v + 1) * fw + 2 * u + 1};
        float nearest = INFINITY;
        for (std::size_t j : block) nearest = std::min(nearest, fine.depth[j]);  // NaN ignored
        float sum = 0;
        int count = 0;
        Eigen::Vector3f normal = Eigen::Vector3f::Zero();
        for (std::size_t j : block) {
          if (!(fine.depth[j] - nearest <= tolerance)) continue;
          sum += fine.depth[j];
          ++count;
          if (average_normals && fine.out.normals[j].allFinite()) normal += fine.out.normals[j];
        }
        const std::size_t i = v * w + u;
        coarse.depth[i] = count > 0 ? sum / float(count) : kNaN;
        if (average_normals) {
          const float length = normal.norm();
          coarse.out.normals[i] =
              length > 0 ? Eigen::Vector3f(normal / length) : Eigen::Vector3f::Constant(kNaN);
        }
        if (with_intensity) {
          float s = 0;
          for (std::size_t j : block) s += fine.out.intensity[j];
          coarse.out.intensity[i] = s / 4;
        }
      }
    }
  });
  return coarse;
}

}  // namespace

std::size_t RgbdPyramid::valid_pixels() const {
  if (levels.empty()) return 0;
  std::size_t n = 0;
  for (const Eigen::Vector3f& p : levels.front().points) n += p.allFinite() ? 1 : 0;
  return n;
}

RgbdPyramid make_rgbd_pyramid(const RgbdFrame& frame, const RgbdPyramidOptions& options) {
  check_frame(frame);
  if (options.levels < 1) throw InvalidArgument("levels", "must be >= 1");
  if (!std::isfinite(options.depth_tolerance) || !(options.depth_tolerance > 0)) {
    throw InvalidArgument("depth_tolerance", "must be finite and > 0 (metres)");
  }
  const bool given_normals = !frame.normals.empty();
  Level level;
  level.out.intrinsics = frame.intrinsics;
  level.depth = frame.depth;
  for (float& z : level.depth) {
    if (!(z > 0) || !std::isfinite(z)) z = kNaN;
  }
  level.out.intensity = frame.intensity;
  if (given_normals) {
    level.out.normals = frame.normals;
    for (std::size_t i = 0; i < level.depth.size(); ++i) {
      if (!std::isfinite(level.depth[i])) level.out.normals[i].setConstant(kNaN);
    }
  }
  RgbdPyramid pyramid;
  for (std::size_t l = 0; l < options.levels; ++l) {
    if (l > 0) {
      const PinholeIntrinsics& k = pyramid.levels.back().intrinsics;
      if (k.width / 2 < kMinLevelSide || k.height / 2 < kMinLevelSide) break;
      level = downsample(level, options.depth_tolerance, given_normals);
      // Averaged given normals stay; where the averaging left none, none are guessed.
    }
    unproject_points(level);
    if (!given_normals) estimate_normals(level, options.depth_tolerance);
    intensity_gradients(level.out);
    pyramid.levels.push_back(level.out);
  }
  return pyramid;
}

}  // namespace cloudforge
