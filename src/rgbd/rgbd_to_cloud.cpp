// Depth + colour images to an organized cloud, one row per parallel task.
#include "cloudforge/rgbd/rgbd_to_cloud.hpp"

#include <cmath>
#include <limits>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/rgbd/intrinsics.hpp"

namespace cloudforge {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

void check_depth_image(const Image& depth) {
  if (depth.empty() || depth.width == 0 || depth.height == 0) {
    throw InvalidArgument("depth", "image is empty");
  }
  if (depth.channels != 1 || depth.type == PixelType::UInt8) {
    throw InvalidArgument("depth",
                          "must be one channel of uint16 (scaled units) or float32 "
                          "(metres), got " +
                              std::to_string(depth.channels) + " channel(s) of " +
                              std::to_string(8 * pixel_type_size(depth.type)) + "-bit");
  }
  if (depth.data.size() != depth.row_bytes() * depth.height) {
    throw InvalidArgument("depth", "data size does not match its shape");
  }
}

void check_colour_image(const Image& colour) {
  if (colour.empty() || colour.width == 0 || colour.height == 0) {
    throw InvalidArgument("colour", "image is empty");
  }
  if (colour.type == PixelType::Float32 || colour.channels == 2) {
    throw InvalidArgument("colour", "must be 8- or 16-bit grey, RGB or RGBA");
  }
  if (colour.data.size() != colour.row_bytes() * colour.height) {
    throw InvalidArgument("colour", "data size does not match its shape");
  }
}

Rgb8 colour_at(const Image& c, std::uint32_t u, std::uint32_t v) {
  auto sample = [&](std::uint32_t ch) -> std::uint8_t {
    if (c.type == PixelType::UInt8) return c.at<std::uint8_t>(u, v, ch);
    return static_cast<std::uint8_t>((c.at<std::uint16_t>(u, v, ch) * 255u + 32767u) / 65535u);
  };
  if (c.channels == 1) {
    const std::uint8_t g = sample(0);
    return {g, g, g};
  }
  return {sample(0), sample(1), sample(2)};
}

}  // namespace

PointCloud rgbd_to_cloud(const Image& depth, const Image* colour,
                         const PinholeIntrinsics& intrinsics, const RgbdOptions& options) {
  check_depth_image(depth);
  check_intrinsics(intrinsics, depth.width, depth.height, "intrinsics");
  check_undistorted(intrinsics, "intrinsics");
  const bool is_float = depth.type == PixelType::Float32;
  const double scale = options.depth_scale.value_or(is_float ? 1.0 : 0.001);
  if (!std::isfinite(scale) || !(scale > 0)) {
    throw InvalidArgument("depth_scale", "must be finite and > 0 (metres per depth unit)");
  }
  if (!std::isfinite(options.max_depth) || options.max_depth < 0) {
    throw InvalidArgument("max_depth", "must be finite and >= 0 (metres; 0 = no limit)");
  }
  if (options.depth_to_colour && !options.colour_intrinsics) {
    throw InvalidArgument("depth_to_colour", "needs colour_intrinsics");
  }
  const bool project = colour != nullptr && options.colour_intrinsics.has_value();
  Eigen::Matrix4d to_colour = options.depth_to_colour.value_or(Eigen::Matrix4d::Identity());
  if (colour != nullptr) {
    check_colour_image(*colour);
    if (project) {
      check_intrinsics(*options.colour_intrinsics, colour->width, colour->height,
                       "colour_intrinsics");
      check_rigid_pose(Eigen::Isometry3d(to_colour), "depth_to_colour");
    } else if (colour->width != depth.width || colour->height != depth.height) {
      throw InvalidArgument("colour", "image is " + std::to_string(colour->width) + " x " +
                                          std::to_string(colour->height) + ", the depth image " +
                                          std::to_string(depth.width) + " x " +
                                          std::to_string(depth.height) +
                                          ": give colour_intrinsics (and depth_to_colour)");
    }
  }

  PointCloud cloud;
  const std::size_t w = depth.width, h = depth.height;
  cloud.points.resize(w * h);
  if (colour != nullptr) cloud.colors.resize(w * h);
  cloud.width = depth.width;
  cloud.height = depth.height;
  // PCL's grabber arithmetic (float, this order): its clouds come out bit for bit.
  const auto fscale = static_cast<float>(scale);
  const float cx = static_cast<float>(intrinsics.cx), cy = static_cast<float>(intrinsics.cy);
  const float inv_fx = 1.0f / static_cast<float>(intrinsics.fx);
  const float inv_fy = 1.0f / static_cast<float>(intrinsics.fy);
  const double max_depth = options.max_depth > 0 ? options.max_depth : INFINITY;
  parallel_for(h, 8, [&](std::size_t row_begin, std::size_t row_end) {
    for (std::size_t v = row_begin; v < row_end; ++v) {
      for (std::size_t u = 0; u < w; ++u) {
        const auto pu = static_cast<std::uint32_t>(u), pv = static_cast<std::uint32_t>(v);
        const float raw = is_float ? depth.at<float>(pu, pv)
                                   : static_cast<float>(depth.at<std::uint16_t>(pu, pv));
        const float z = raw * fscale;
        bool valid = std::isfinite(z) && z > 0 && z <= max_depth;
        Eigen::Vector3f& p = cloud.points[v * w + u];
        if (valid) {
          p = {(static_cast<float>(u) - cx) * z * inv_fx, (static_cast<float>(v) - cy) * z * inv_fy,
               z};
          valid = p.allFinite();  // a depth near float's limit overflows x or y to infinity
        }
        if (!valid) p.setConstant(kNaN);
        if (colour == nullptr) continue;
        if (!project) {
          cloud.colors[v * w + u] = colour_at(*colour, pu, pv);
          continue;
        }
        if (!valid) continue;  // black: an invalid point has nowhere to project
        const Eigen::Vector3d q = (to_colour * p.cast<double>().homogeneous()).head<3>();
        if (!(q.z() > 0)) continue;
        const Eigen::Vector2d px = options.colour_intrinsics->project(q);
        const double cu = std::floor(px.x() + 0.5), cv = std::floor(px.y() + 0.5);
        if (cu >= 0 && cv >= 0 && cu < colour->width && cv < colour->height) {
          cloud.colors[v * w + u] =
              colour_at(*colour, static_cast<std::uint32_t>(cu), static_cast<std::uint32_t>(cv));
        }
      }
    }
  });
  return cloud;
}

Image cloud_to_depth_image(const PointCloud& cloud, const DepthImageOptions& options) {
  cloud.validate();
  if (!cloud.is_organized() || cloud.width == 0) {
    throw InvalidArgument("cloud", "must be organized (height > 1) to make a depth image");
  }
  if (options.type != PixelType::UInt16 && options.type != PixelType::Float32) {
    throw InvalidArgument("type", "must be UInt16 or Float32");
  }
  const bool is_float = options.type == PixelType::Float32;
  const double scale = options.depth_scale.value_or(is_float ? 1.0 : 0.001);
  if (!std::isfinite(scale) || !(scale > 0)) {
    throw InvalidArgument("depth_scale", "must be finite and > 0 (metres per depth unit)");
  }
  Image image = Image::make(cloud.width, cloud.height, 1, options.type);
  const bool moved = !cloud.sensor_pose.matrix().isIdentity(0);
  const Eigen::Isometry3f to_sensor = cloud.sensor_pose.inverse();
  parallel_for(cloud.height, 8, [&](std::size_t row_begin, std::size_t row_end) {
    for (std::size_t v = row_begin; v < row_end; ++v) {
      for (std::size_t u = 0; u < cloud.width; ++u) {
        const Eigen::Vector3f& p = cloud.points[v * cloud.width + u];
        const double z = moved ? (to_sensor * p).z() : p.z();
        const double units = std::isfinite(z) && z > 0 ? z / scale : 0;  // 0: invalid
        const auto pu = static_cast<std::uint32_t>(u), pv = static_cast<std::uint32_t>(v);
        if (is_float) {
          image.at<float>(pu, pv) = static_cast<float>(units);
        } else {
          const double rounded = std::floor(units + 0.5);
          image.at<std::uint16_t>(pu, pv) =
              rounded <= 65535 ? static_cast<std::uint16_t>(rounded) : std::uint16_t{0};
        }
      }
    }
  });
  return image;
}

}  // namespace cloudforge
