// RGB-D odometry frames from depth (+ colour) images or from organized clouds (ray-casts).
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

void check_image(const Image& image, const char* name) {
  if (image.empty() || image.width == 0 || image.height == 0) {
    throw InvalidArgument(name, "image is empty");
  }
  if (image.data.size() != image.row_bytes() * image.height) {
    throw InvalidArgument(name, "data size does not match its shape");
  }
}

float grey_at(const Image& c, std::uint32_t u, std::uint32_t v) {
  const float full = c.type == PixelType::UInt8 ? 255.0f : 65535.0f;
  auto sample = [&](std::uint32_t ch) -> float {
    return c.type == PixelType::UInt8 ? float(c.at<std::uint8_t>(u, v, ch))
                                      : float(c.at<std::uint16_t>(u, v, ch));
  };
  if (c.channels < 3) return sample(0) / full;
  return (0.299f * sample(0) + 0.587f * sample(1) + 0.114f * sample(2)) / full;
}

}  // namespace

RgbdFrame make_rgbd_frame(const Image& depth, const Image* colour,
                          const PinholeIntrinsics& intrinsics, const RgbdFrameOptions& options) {
  check_image(depth, "depth");
  if (depth.channels != 1 || depth.type == PixelType::UInt8) {
    throw InvalidArgument("depth", "must be one channel of uint16 (scaled units) or float32");
  }
  check_intrinsics(intrinsics, depth.width, depth.height, "intrinsics");
  check_undistorted(intrinsics, "intrinsics");
  const bool is_float = depth.type == PixelType::Float32;
  const double scale = options.depth_scale.value_or(is_float ? 1.0 : 0.001);
  if (!std::isfinite(scale) || !(scale > 0)) {
    throw InvalidArgument("depth_scale", "must be finite and > 0 (metres per depth unit)");
  }
  if (!std::isfinite(options.min_depth) || options.min_depth < 0) {
    throw InvalidArgument("min_depth", "must be finite and >= 0 (metres)");
  }
  if (!std::isfinite(options.max_depth) || !(options.max_depth > options.min_depth)) {
    throw InvalidArgument("max_depth", "must be finite and > min_depth (metres)");
  }
  if (colour != nullptr) {
    check_image(*colour, "colour");
    if (colour->type == PixelType::Float32 || colour->channels == 2) {
      throw InvalidArgument("colour", "must be 8- or 16-bit grey, RGB or RGBA");
    }
    if (colour->width != depth.width || colour->height != depth.height) {
      throw InvalidArgument("colour", "image is " + std::to_string(colour->width) + " x " +
                                          std::to_string(colour->height) + ", the depth image " +
                                          std::to_string(depth.width) + " x " +
                                          std::to_string(depth.height) +
                                          ": register it to the depth camera first");
    }
  }
  RgbdFrame frame;
  frame.intrinsics = intrinsics;
  frame.intrinsics.width = depth.width;
  frame.intrinsics.height = depth.height;
  const std::size_t w = depth.width, h = depth.height;
  frame.depth.resize(w * h);
  if (colour != nullptr) frame.intensity.resize(w * h);
  parallel_for(h, 8, [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = begin; v < end; ++v) {
      for (std::size_t u = 0; u < w; ++u) {
        const auto pu = static_cast<std::uint32_t>(u), pv = static_cast<std::uint32_t>(v);
        const double raw =
            is_float ? double(depth.at<float>(pu, pv)) : double(depth.at<std::uint16_t>(pu, pv));
        const double z = raw * scale;
        const bool valid =
            std::isfinite(z) && z > 0 && z >= options.min_depth && z <= options.max_depth;
        frame.depth[v * w + u] = valid ? static_cast<float>(z) : kNaN;
        if (colour != nullptr) frame.intensity[v * w + u] = grey_at(*colour, pu, pv);
      }
    }
  });
  return frame;
}

RgbdFrame rgbd_frame_from_cloud(const PointCloud& cloud, const PinholeIntrinsics& intrinsics) {
  cloud.validate();
  if (!cloud.is_organized() || cloud.width == 0) {
    throw InvalidArgument("cloud", "must be organized (height > 1)");
  }
  check_intrinsics(intrinsics, cloud.width, cloud.height, "intrinsics");
  check_undistorted(intrinsics, "intrinsics");
  RgbdFrame frame;
  frame.intrinsics = intrinsics;
  frame.intrinsics.width = cloud.width;
  frame.intrinsics.height = cloud.height;
  const std::size_t n = cloud.points.size();
  const bool moved = !cloud.sensor_pose.matrix().isIdentity(0);
  const Eigen::Isometry3f to_camera = cloud.sensor_pose.inverse();
  const bool with_normals = cloud.normals.size() == n;
  const bool with_intensity = cloud.intensity.size() == n;
  const bool with_colours = !with_intensity && cloud.colors.size() == n;
  frame.depth.resize(n);
  if (with_normals) frame.normals.resize(n);
  if (with_intensity || with_colours) frame.intensity.resize(n);
  parallel_for(n, 4096, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const Eigen::Vector3f p =
          moved ? Eigen::Vector3f(to_camera * cloud.points[i]) : cloud.points[i];
      const bool valid = p.allFinite() && p.z() > 0;
      frame.depth[i] = valid ? p.z() : kNaN;
      if (with_normals) {
        const Eigen::Vector3f m =
            moved ? Eigen::Vector3f(to_camera.linear() * cloud.normals[i]) : cloud.normals[i];
        const bool usable = valid && m.allFinite() && m.squaredNorm() > 0;
        // Facing the camera, as the pyramid's own normals do.
        frame.normals[i] = usable ? Eigen::Vector3f(m.dot(p) > 0 ? -m.normalized() : m.normalized())
                                  : Eigen::Vector3f::Constant(kNaN);
      }
      if (with_intensity) {
        frame.intensity[i] = cloud.intensity[i];
      } else if (with_colours) {
        const Rgb8 c = cloud.colors[i];
        frame.intensity[i] = (0.299f * c.r + 0.587f * c.g + 0.114f * c.b) / 255.0f;
      }
    }
  });
  return frame;
}

}  // namespace cloudforge
