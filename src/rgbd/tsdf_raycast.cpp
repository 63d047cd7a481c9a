// Ray casting the hashed volume: per pixel, march along the ray through the trilinear TSDF,
// jumping over blocks that are not allocated, and stop at the first crossing from in front of
// the surface to behind it.
#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/rgbd/intrinsics.hpp"
#include "cloudforge/rgbd/tsdf_volume.hpp"
#include "rgbd/tsdf_store.hpp"

namespace cloudforge {
namespace {

using rgbd::detail::Block;
using rgbd::detail::BlockKey;
using rgbd::detail::kSide;
using rgbd::detail::voxel_index;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

struct Sample {
  float tsdf = 0;
  Eigen::Vector3f colour = Eigen::Vector3f::Zero();
};

// Voxel lookups with the last block remembered: the eight corners of a sample, and the samples
// along a ray, mostly fall in one block.
class VoxelReader {
 public:
  explicit VoxelReader(const TsdfVolume::Store& store) : store_(store) {}

  const Block* block(const BlockKey& key) {
    if (key != key_) {
      key_ = key;
      block_ = store_.find(key);
    }
    return block_;
  }

  // The trilinear TSDF (and colour) at grid coordinates g (voxel centres at integers); false
  // when a corner was never observed.
  bool sample(const Eigen::Vector3d& g, bool with_colour, Sample& out) {
    const Eigen::Vector3d base = g.array().floor();
    const Eigen::Vector3d t = g - base;
    const std::array<std::int64_t, 3> v0{static_cast<std::int64_t>(base.x()),
                                         static_cast<std::int64_t>(base.y()),
                                         static_cast<std::int64_t>(base.z())};
    out = {};
    // All eight corners inside one block (most samples): one lookup.
    if (((v0[0] & 7) < 7) && ((v0[1] & 7) < 7) && ((v0[2] & 7) < 7)) {
      const Block* b =
          block({static_cast<std::int32_t>(v0[0] >> 3), static_cast<std::int32_t>(v0[1] >> 3),
                 static_cast<std::int32_t>(v0[2] >> 3)});
      if (b == nullptr) return false;
      const int i0 = voxel_index(static_cast<int>(v0[0] & 7), static_cast<int>(v0[1] & 7),
                                 static_cast<int>(v0[2] & 7));
      for (int c = 0; c < 8; ++c) {
        const int i = i0 + (c & 1) + kSide * (c >> 1 & 1) + kSide * kSide * (c >> 2 & 1);
        if (!(b->weight[i] > 0)) return false;
        accumulate(*b, i, c, t, with_colour, out);
      }
      return true;
    }
    for (int c = 0; c < 8; ++c) {
      const std::array<std::int64_t, 3> v{v0[0] + (c & 1), v0[1] + (c >> 1 & 1),
                                          v0[2] + (c >> 2 & 1)};
      const Block* b =
          block({static_cast<std::int32_t>(v[0] >> 3), static_cast<std::int32_t>(v[1] >> 3),
                 static_cast<std::int32_t>(v[2] >> 3)});
      if (b == nullptr) return false;
      const int i = voxel_index(static_cast<int>(v[0] & 7), static_cast<int>(v[1] & 7),
                                static_cast<int>(v[2] & 7));
      if (!(b->weight[i] > 0)) return false;
      accumulate(*b, i, c, t, with_colour, out);
    }
    return true;
  }

 private:
  // Adds corner c (voxel i of b) with its trilinear weight at fractions t.
  static void accumulate(const Block& b, int i, int c, const Eigen::Vector3d& t, bool with_colour,
                         Sample& out) {
    const double w = ((c & 1) ? t.x() : 1 - t.x()) * ((c >> 1 & 1) ? t.y() : 1 - t.y()) *
                     ((c >> 2 & 1) ? t.z() : 1 - t.z());
    out.tsdf += static_cast<float>(w) * b.tsdf[i];
    if (with_colour) {
      const Rgb8 rgb = b.colour[i];
      out.colour += static_cast<float>(w) * Eigen::Vector3f(rgb.r, rgb.g, rgb.b);
    }
  }

  const TsdfVolume::Store& store_;
  BlockKey key_{INT32_MIN, INT32_MIN, INT32_MIN};
  const Block* block_ = nullptr;
};

void check_raycast(const PinholeIntrinsics& k, const Eigen::Isometry3d& camera_to_world,
                   double min_depth, double max_depth) {
  check_intrinsics(k, k.width, k.height, "intrinsics");
  if (k.width == 0 || k.height == 0) throw InvalidArgument("intrinsics", "need the image size");
  check_undistorted(k, "intrinsics");
  check_rigid_pose(camera_to_world, "camera_to_world");
  if (!(min_depth > 0) || !(max_depth > min_depth) || !std::isfinite(max_depth)) {
    throw InvalidArgument("min_depth", "need 0 < min_depth < max_depth, both finite");
  }
}

// The ray parameter (camera z) at which grid point floor(g) leaves the block it is in, for the
// ray g(t) = origin + direction * t.
double block_exit(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t,
                  const Eigen::Vector3d& g) {
  double exit = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (direction[a] == 0) continue;
    const double block = std::floor(std::floor(g[a]) / kSide);
    const double face = direction[a] > 0 ? (block + 1) * kSide : block * kSide;
    exit = std::min(exit, (face - origin[a]) / direction[a]);
  }
  return std::max(exit, t) + 1e-9;
}

// Narrows [t, last] to the ray's stretch inside the box [lo, hi] (empty: t > last).
void clip_to_box(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                 const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double& t, double& last) {
  for (int a = 0; a < 3; ++a) {
    if (direction[a] == 0) {
      if (origin[a] < lo[a] || origin[a] > hi[a]) t = INFINITY;
      continue;
    }
    double enter = (lo[a] - origin[a]) / direction[a], leave = (hi[a] - origin[a]) / direction[a];
    if (enter > leave) std::swap(enter, leave);
    t = std::max(t, enter);
    last = std::min(last, leave);
  }
}

}  // namespace

PointCloud TsdfVolume::raycast(const PinholeIntrinsics& k, const Eigen::Isometry3d& camera_to_world,
                               double min_depth, double max_depth) const {
  check_raycast(k, camera_to_world, min_depth, max_depth);
  const std::size_t w = k.width, h = k.height;
  const bool colour = options_.with_color;
  PointCloud out;
  out.width = k.width;
  out.height = k.height;
  out.points.assign(w * h, Eigen::Vector3f::Constant(kNaN));
  out.normals.assign(w * h, Eigen::Vector3f::Constant(kNaN));
  if (colour) out.colors.assign(w * h, Rgb8{});
  const double vl = options_.voxel_length, trunc = options_.sdf_trunc;
  const Eigen::Matrix3d r = camera_to_world.linear();
  // Grid coordinates: voxel centres at integers.
  const Eigen::Vector3d origin =
      camera_to_world.translation() / vl - Eigen::Vector3d::Constant(0.5);
  // The allocated blocks' bounds in grid coordinates: rays start where they enter them.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (const BlockKey& key : store_->keys) {
    const Eigen::Vector3d corner(key.x, key.y, key.z);
    lo = lo.cwiseMin(corner * kSide);
    hi = hi.cwiseMax((corner + Eigen::Vector3d::Ones()) * kSide);
  }
  parallel_for(h, 4, [&](std::size_t rb, std::size_t re) {
    VoxelReader reader(*store_);
    Sample s, probe;
    for (std::size_t v = rb; v < re; ++v) {
      for (std::size_t u = 0; u < w; ++u) {
        const Eigen::Vector3d ray((double(u) - k.cx) / k.fx, (double(v) - k.cy) / k.fy, 1.0);
        const Eigen::Vector3d direction = r * ray / vl;  // grid units per metre of camera z
        const double metres_per_z = ray.norm();
        double t = min_depth, previous_t = 0, last = max_depth;
        clip_to_box(origin, direction, lo, hi, t, last);
        float previous = kNaN;
        double hit = -1;
        while (t <= last) {
          const Eigen::Vector3d g = origin + direction * t;
          const BlockKey key{static_cast<std::int32_t>(std::floor(std::floor(g.x()) / kSide)),
                             static_cast<std::int32_t>(std::floor(std::floor(g.y()) / kSide)),
                             static_cast<std::int32_t>(std::floor(std::floor(g.z()) / kSide))};
          if (reader.block(key) == nullptr) {
            previous = kNaN;
            t = block_exit(origin, direction, t, g);
            continue;
          }
          if (!reader.sample(g, false, s)) {
            previous = kNaN;
            t += vl / metres_per_z;
            continue;
          }
          if (previous > 0 && s.tsdf < 0) {
            hit = previous_t + (t - previous_t) * previous / (previous - s.tsdf);
            break;
          }
          if (previous < 0 && s.tsdf > 0) break;  // a back face: what lies beyond is hidden
          previous = s.tsdf;
          previous_t = t;
          t += std::max(vl, 0.8 * trunc * double(s.tsdf)) / metres_per_z;
        }
        if (hit < 0) continue;
        const Eigen::Vector3d g = origin + direction * hit;
        Eigen::Vector3d gradient;
        bool ok = true;
        for (int a = 0; a < 3 && ok; ++a) {
          Eigen::Vector3d step = Eigen::Vector3d::Zero();
          step[a] = 1;
          float plus = 0;
          ok = reader.sample(g + step, false, probe);
          plus = probe.tsdf;
          ok = ok && reader.sample(g - step, false, probe);
          gradient[a] = double(plus) - double(probe.tsdf);
        }
        const std::size_t pixel = v * w + u;
        out.points[pixel] = (ray * hit).cast<float>();
        if (ok && gradient.norm() > 0) {
          Eigen::Vector3d n = r.transpose() * gradient.normalized();
          if (n.dot(ray) > 0) n = -n;  // facing the camera
          out.normals[pixel] = n.cast<float>();
        }
        if (colour && reader.sample(g, true, s)) {
          const auto c8 = [](float c) {
            return static_cast<std::uint8_t>(std::clamp(std::lround(c), 0L, 255L));
          };
          out.colors[pixel] = {c8(s.colour.x()), c8(s.colour.y()), c8(s.colour.z())};
        }
      }
    }
  });
  return out;
}

}  // namespace cloudforge
