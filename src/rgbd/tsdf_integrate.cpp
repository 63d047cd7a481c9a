// TSDF integration: block allocation along the rays of the valid pixels, then a projective
// update of every voxel of the blocks in the frustum. Each voxel is written by one task only,
// in a fixed order of arithmetic, so the volume is the same whatever the thread count.
#include <algorithm>
#include <array>
#include <atomic>
#include <climits>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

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

constexpr std::size_t kRowChunk = 8;  // rows per allocation task (fixed: output order)

void check_frame(const Image& depth, const Image* colour, const PinholeIntrinsics& intrinsics,
                 const Eigen::Isometry3d& camera_to_world) {
  if (depth.empty() || depth.width == 0 || depth.height == 0) {
    throw InvalidArgument("depth", "image is empty");
  }
  if (depth.channels != 1 || depth.type == PixelType::UInt8 ||
      depth.data.size() != depth.row_bytes() * depth.height) {
    throw InvalidArgument("depth", "must be one channel of uint16 or float32 of its size");
  }
  check_intrinsics(intrinsics, depth.width, depth.height, "intrinsics");
  check_undistorted(intrinsics, "intrinsics");
  check_rigid_pose(camera_to_world, "camera_to_world");
  if (colour == nullptr) return;
  if (colour->width != depth.width || colour->height != depth.height) {
    throw InvalidArgument("colour", "image is " + std::to_string(colour->width) + " x " +
                                        std::to_string(colour->height) + ", the depth image " +
                                        std::to_string(depth.width) + " x " +
                                        std::to_string(depth.height));
  }
  if (colour->type != PixelType::UInt8 || colour->channels == 2 ||
      colour->data.size() != colour->row_bytes() * colour->height) {
    throw InvalidArgument("colour", "must be 8-bit grey, RGB or RGBA of its size");
  }
}

// Depth in metres per pixel, 0 where invalid.
std::vector<float> depth_metres(const Image& depth, double scale, double max_depth) {
  const std::size_t w = depth.width, h = depth.height;
  std::vector<float> out(w * h, 0.0f);
  const double limit = max_depth > 0 ? max_depth : INFINITY;
  parallel_for(h, kRowChunk, [&](std::size_t b, std::size_t e) {
    for (std::size_t v = b; v < e; ++v) {
      for (std::size_t u = 0; u < w; ++u) {
        const auto pu = static_cast<std::uint32_t>(u), pv = static_cast<std::uint32_t>(v);
        const double raw = depth.type == PixelType::Float32
                               ? static_cast<double>(depth.at<float>(pu, pv))
                               : static_cast<double>(depth.at<std::uint16_t>(pu, pv));
        const double z = raw * scale;
        if (std::isfinite(z) && z > 0 && z <= limit) out[v * w + u] = static_cast<float>(z);
      }
    }
  });
  return out;
}

struct Frame {
  const std::vector<float>& depth;
  const Image* colour;
  const PinholeIntrinsics& k;
  Eigen::Isometry3d camera_to_world, world_to_camera;
  std::size_t w, h;
};

// Appends the blocks a segment from `a` to `b` (in block units) crosses, in order: a 3D DDA
// (Amanatides and Woo) stepping from cell to cell through the face it leaves by. A small
// direct-mapped cache of recent keys drops most repeats, which neighbouring rays share.
struct BlockCollector {
  std::vector<BlockKey> keys;
  std::array<BlockKey, 256> recent;
  BlockCollector() { recent.fill({INT32_MIN, INT32_MIN, INT32_MIN}); }

  void add(const BlockKey& key) {
    BlockKey& slot = recent[rgbd::detail::BlockKeyHash{}(key)&255U];
    if (slot == key) return;
    slot = key;
    keys.push_back(key);
  }
  void add_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    const Eigen::Vector3d d = b - a;
    std::array<std::int32_t, 3> cell{}, step{};
    std::array<double, 3> t_max{}, t_delta{};
    int steps = 0;
    for (int i = 0; i < 3; ++i) {
      cell[i] = static_cast<std::int32_t>(std::floor(a[i]));
      const auto last = static_cast<std::int32_t>(std::floor(b[i]));
      steps += std::abs(last - cell[i]);
      step[i] = d[i] > 0 ? 1 : (d[i] < 0 ? -1 : 0);
      t_delta[i] = step[i] == 0 ? INFINITY : 1 / std::abs(d[i]);
      t_max[i] = step[i] == 0 ? INFINITY
                              : (step[i] > 0 ? cell[i] + 1 - a[i] : a[i] - cell[i]) * t_delta[i];
    }
    add({cell[0], cell[1], cell[2]});
    for (int s = 0; s < steps; ++s) {
      const int i =
          t_max[0] <= t_max[1] ? (t_max[0] <= t_max[2] ? 0 : 2) : (t_max[1] <= t_max[2] ? 1 : 2);
      cell[i] += step[i];
      t_max[i] += t_delta[i];
      add({cell[0], cell[1], cell[2]});
    }
  }
};

BlockKey block_of(const Eigen::Vector3d& p) {
  return {static_cast<std::int32_t>(std::floor(p.x())),
          static_cast<std::int32_t>(std::floor(p.y())),
          static_cast<std::int32_t>(std::floor(p.z()))};
}

// The sorted, distinct blocks the rays of the valid pixels cross within +-sdf_trunc.
std::vector<BlockKey> touched_blocks(const Frame& f, const TsdfOptions& o) {
  const double block_length = o.voxel_length * kSide;
  const std::size_t stride = o.allocation_stride;
  const std::size_t chunks = (f.h + kRowChunk - 1) / kRowChunk;
  std::vector<std::vector<BlockKey>> per_chunk(chunks);
  // Blocks the memory limit allows (without colour: the smallest a block can be).
  const std::size_t max_blocks =
      o.max_memory_bytes == 0 ? 0 : static_cast<std::size_t>(o.max_memory_bytes / sizeof(Block));
  std::atomic<bool> too_many{false};
  // In block units: the camera centre, the truncation, and each column's ray slope x / z.
  const double inv_block = 1 / block_length, reach_blocks = o.sdf_trunc / block_length;
  const Eigen::Vector3d origin = f.camera_to_world.translation() * inv_block;
  const Eigen::Matrix3d r = f.camera_to_world.linear();
  std::vector<double> xs(f.w);
  for (std::size_t u = 0; u < f.w; ++u) xs[u] = (double(u) - f.k.cx) / f.k.fx;
  parallel_for(chunks, 1, [&](std::size_t b, std::size_t e) {
    for (std::size_t c = b; c < e; ++c) {
      BlockCollector collector;
      BlockKey last_a{INT32_MIN, INT32_MIN, INT32_MIN}, last_z = last_a;
      for (std::size_t v = c * kRowChunk; v < std::min(f.h, (c + 1) * kRowChunk); ++v) {
        if (v % stride != 0) continue;
        const double y = (double(v) - f.k.cy) / f.k.fy;
        const Eigen::Vector3d row_ray = r.col(1) * y + r.col(2);
        for (std::size_t u = 0; u < f.w; u += stride) {
          const double d = f.depth[v * f.w + u];
          if (d <= 0) continue;
          // The pixel's ray (z = 1) in world axes; the surface at depth d along it.
          const Eigen::Vector3d ray = row_ray + r.col(0) * xs[u];
          const double inv_length = 1 / std::sqrt(xs[u] * xs[u] + y * y + 1);
          const Eigen::Vector3d surface = origin + ray * (d * inv_block);
          const Eigen::Vector3d reach = ray * (reach_blocks * inv_length);
          const Eigen::Vector3d from = surface - reach, to = surface + reach;
          const BlockKey a = block_of(from), z = block_of(to);
          // Most segments end in the block they start in or in its face neighbour: those two are
          // all they cross, without walking (the walk is most of the allocation's time).
          if (std::abs(a.x - z.x) + std::abs(a.y - z.y) + std::abs(a.z - z.z) <= 1) {
            if (a == last_a && z == last_z) continue;  // the pixel before's blocks
            last_a = a;
            last_z = z;
            collector.add(a);
            collector.add(z);
            continue;
          }
          collector.add_segment(from, to);
        }
      }
      std::vector<BlockKey>& keys = collector.keys;
      std::sort(keys.begin(), keys.end());
      keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
      // Eight rows alone reaching the limit: stop before the merge multiplies it.
      if (max_blocks > 0 && keys.size() > max_blocks) too_many = true;
      per_chunk[c] = std::move(keys);
    }
  });
  if (too_many) {
    throw InvalidArgument("max_memory_bytes",
                          "this frame alone would allocate more blocks than the limit allows: a "
                          "larger voxel, a smaller truncation or max_depth, or check the depth "
                          "scale");
  }
  std::vector<BlockKey> all;
  for (const auto& keys : per_chunk) all.insert(all.end(), keys.begin(), keys.end());
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  return all;
}

// False when the block's bounding sphere is behind the camera or projects beside the image.
bool in_frustum(const BlockKey& key, const Frame& f, double voxel_length, double far) {
  const double block_length = voxel_length * kSide;
  const Eigen::Vector3d centre =
      (Eigen::Vector3d(key.x, key.y, key.z) + Eigen::Vector3d::Constant(0.5)) * block_length;
  const double r = 0.5 * std::sqrt(3.0) * block_length;
  const Eigen::Vector3d q = f.world_to_camera * centre;
  if (q.z() + r <= 0 || q.z() - r > far) return false;
  if (q.z() - r <= 0) return true;  // straddles the camera plane: let the voxels decide
  const double near = q.z() - r;
  const double u_lo = f.k.cx + f.k.fx * std::min((q.x() - r) / near, (q.x() - r) / (q.z() + r));
  const double u_hi = f.k.cx + f.k.fx * std::max((q.x() + r) / near, (q.x() + r) / (q.z() + r));
  const double v_lo = f.k.cy + f.k.fy * std::min((q.y() - r) / near, (q.y() - r) / (q.z() + r));
  const double v_hi = f.k.cy + f.k.fy * std::max((q.y() + r) / near, (q.y() + r) / (q.z() + r));
  return u_hi >= -0.5 && v_hi >= -0.5 && u_lo <= double(f.w) - 0.5 && v_lo <= double(f.h) - 0.5;
}

Rgb8 colour_at(const Image& c, std::size_t pixel) {
  const std::uint8_t* p = reinterpret_cast<const std::uint8_t*>(c.data.data()) + pixel * c.channels;
  return c.channels == 1 ? Rgb8{p[0], p[0], p[0]} : Rgb8{p[0], p[1], p[2]};
}

std::uint8_t blend(std::uint8_t old, std::uint8_t seen, float w) {
  // Non-negative, so adding a half and truncating rounds as lround does (halves up), without
  // the library call.
  return static_cast<std::uint8_t>((float(old) * w + float(seen)) / (w + 1) + 0.5f);
}

void integrate_block(Block& block, const BlockKey& key, const Frame& f, const TsdfOptions& o) {
  const double vl = o.voxel_length;
  const auto trunc = static_cast<float>(o.sdf_trunc);
  // Voxel centres in the camera frame step by a fixed vector along each axis: one transform per
  // block, additions per voxel.
  const Eigen::Vector3d first =
      f.world_to_camera * Eigen::Vector3d(vl * (key.x * kSide + 0.5), vl * (key.y * kSide + 0.5),
                                          vl * (key.z * kSide + 0.5));
  const Eigen::Matrix3d step = f.world_to_camera.linear() * vl;
  for (int z = 0; z < kSide; ++z) {
    for (int y = 0; y < kSide; ++y) {
      const Eigen::Vector3d row = first + step.col(1) * y + step.col(2) * z;
      for (int x = 0; x < kSide; ++x) {
        const Eigen::Vector3d q = row + step.col(0) * x;
        if (!(q.z() > 0)) continue;
        const double inv_z = 1 / q.z();
        const double u = std::floor(f.k.fx * q.x() * inv_z + f.k.cx + 0.5);
        const double v = std::floor(f.k.fy * q.y() * inv_z + f.k.cy + 0.5);
        if (u < 0 || v < 0 || u >= double(f.w) || v >= double(f.h)) continue;
        const std::size_t pixel = static_cast<std::size_t>(v) * f.w + static_cast<std::size_t>(u);
        const float d = f.depth[pixel];
        if (d <= 0) continue;
        const float sdf = d - static_cast<float>(q.z());
        if (sdf < -trunc) continue;
        const float observed = std::min(1.0f, sdf / trunc);
        const int i = rgbd::detail::voxel_index(x, y, z);
        const float w = block.weight[i];
        block.tsdf[i] = (block.tsdf[i] * w + observed) / (w + 1);
        block.weight[i] = w + 1;
        if (f.colour != nullptr && !block.colour.empty()) {
          const Rgb8 seen = colour_at(*f.colour, pixel);
          Rgb8& c = block.colour[i];
          c = {blend(c.r, seen.r, w), blend(c.g, seen.g, w), blend(c.b, seen.b, w)};
        }
      }
    }
  }
}

}  // namespace

void TsdfVolume::integrate(const Image& depth, const Image* colour,
                           const PinholeIntrinsics& intrinsics,
                           const Eigen::Isometry3d& camera_to_world) {
  check_frame(depth, colour, intrinsics, camera_to_world);
  if (options_.with_color && colour == nullptr) {
    throw InvalidArgument("colour", "is missing while with_color is set");
  }
  const double scale =
      options_.depth_scale.value_or(depth.type == PixelType::Float32 ? 1.0 : 0.001);
  const std::vector<float> metres = depth_metres(depth, scale, options_.max_depth);
  const Frame f{metres,          options_.with_color ? colour : nullptr,   intrinsics,
                camera_to_world, camera_to_world.inverse(Eigen::Isometry), depth.width,
                depth.height};
  const float deepest = *std::max_element(metres.begin(), metres.end());
  // Block coordinates (and voxel indices, 8 per block) must stay well inside 32 bits.
  const double reach = camera_to_world.translation().norm() + deepest + options_.sdf_trunc;
  if (reach / (options_.voxel_length * rgbd::detail::kSide) > double(1 << 27)) {
    throw InvalidArgument("camera_to_world",
                          "puts the frame beyond the volume's range (2^27 blocks from the origin)");
  }
  const std::vector<BlockKey> touched = touched_blocks(f, options_);
  if (options_.max_memory_bytes > 0) {
    const std::size_t fresh = static_cast<std::size_t>(
        std::count_if(touched.begin(), touched.end(),
                      [&](const BlockKey& k) { return !store_->index.contains(k); }));
    const double per_block =
        double(memory_bytes()) / double(std::max<std::size_t>(1, block_count()));
    const double estimate =
        double(memory_bytes()) +
        double(fresh) *
            (block_count() > 0
                 ? per_block
                 : double(sizeof(Block) + (options_.with_color ? rgbd::detail::kVoxels * 3 : 0)));
    if (estimate > double(options_.max_memory_bytes)) {
      throw InvalidArgument(
          "max_memory_bytes",
          "this frame would take the volume to " +
              std::to_string(estimate / double(1ULL << 30)).substr(0, 5) + " GiB (" +
              std::to_string(block_count() + fresh) + " blocks of " +
              std::to_string(rgbd::detail::kSide) + "^3 voxels), above the limit of " +
              std::to_string(double(options_.max_memory_bytes) / double(1ULL << 30)).substr(0, 5) +
              " GiB: a larger voxel, a smaller truncation or max_depth, or check the depth scale");
    }
  }
  for (const BlockKey& key : touched) {
    if (store_->index.contains(key)) continue;
    store_->index.emplace(key, static_cast<std::uint32_t>(store_->blocks.size()));
    store_->keys.push_back(key);
    auto block = std::make_unique<Block>();
    if (options_.with_color) block->colour.assign(rgbd::detail::kVoxels, Rgb8{});
    store_->blocks.push_back(std::move(block));
  }
  const double far = deepest + options_.sdf_trunc;
  parallel_for(store_->blocks.size(), 4, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      if (in_frustum(store_->keys[i], f, options_.voxel_length, far)) {
        integrate_block(*store_->blocks[i], store_->keys[i], f, options_);
      }
    }
  });
}

}  // namespace cloudforge
