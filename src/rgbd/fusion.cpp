// Frame files into a TSDF volume: each image read and checked against the calibration, then
// integrated at its pose; errors name the file at fault.
#include "cloudforge/rgbd/fusion.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/image/image_io.hpp"

namespace cloudforge {

std::vector<RgbdFrameFiles> pair_rgbd_frames(const std::vector<std::string>& depth,
                                             const std::vector<std::string>& colour) {
  if (!colour.empty() && colour.size() != depth.size()) {
    const std::string& unpaired =
        colour.size() > depth.size() ? colour[depth.size()] : depth[colour.size()];
    throw InvalidArgument("colour", std::to_string(colour.size()) + " colour images for " +
                                        std::to_string(depth.size()) +
                                        " depth images; the first without a partner is " +
                                        unpaired);
  }
  std::vector<RgbdFrameFiles> frames;
  for (std::size_t i = 0; i < depth.size(); ++i) {
    frames.push_back({depth[i], colour.empty() ? std::string() : colour[i]});
  }
  return frames;
}

namespace {

std::size_t valid_depths(const Image& depth, double scale, double max_depth) {
  std::size_t n = 0;
  for (std::uint32_t v = 0; v < depth.height; ++v) {
    for (std::uint32_t u = 0; u < depth.width; ++u) {
      const double z = scale * (depth.type == PixelType::Float32
                                    ? static_cast<double>(depth.at<float>(u, v))
                                    : static_cast<double>(depth.at<std::uint16_t>(u, v)));
      n += std::isfinite(z) && z > 0 && (max_depth == 0 || z <= max_depth);
    }
  }
  return n;
}

}  // namespace

RgbdFusion fuse_rgbd_frames(std::span<const RgbdFrameFiles> frames,
                            const RgbdCalibration& calibration,
                            std::span<const Eigen::Isometry3d> poses, TsdfOptions options,
                            const Progress& progress) {
  if (poses.size() != frames.size()) {
    throw InvalidArgument("poses", std::to_string(poses.size()) + " poses for " +
                                       std::to_string(frames.size()) + " frames");
  }
  const bool with_colour =
      std::any_of(frames.begin(), frames.end(), [](const auto& f) { return !f.colour.empty(); });
  options.with_color = options.with_color && with_colour;
  RgbdFusion out{TsdfVolume(options), {}};  // options checked before any file is read
  PixelType first_type = PixelType::UInt16;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    progress.check_cancelled();
    const RgbdFrameFiles& f = frames[i];
    const Image depth = read_image(f.depth);
    if (depth.channels != 1 || depth.type == PixelType::UInt8) {
      throw IoError(f.depth,
                    "a depth image must be one channel of 16-bit units or 32-bit float "
                    "metres");
    }
    const PinholeIntrinsics& k = calibration.depth;
    if (k.width != 0 && (depth.width != k.width || depth.height != k.height)) {
      throw IoError(f.depth, "is " + std::to_string(depth.width) + " x " +
                                 std::to_string(depth.height) + ", the depth intrinsics' " +
                                 std::to_string(k.width) + " x " + std::to_string(k.height));
    }
    std::optional<Image> colour;
    if (options.with_color) {
      if (f.colour.empty()) throw IoError(f.depth, "this frame has no colour image, others do");
      colour = read_image(f.colour);
      if (colour->width != depth.width || colour->height != depth.height) {
        throw IoError(f.colour, "is " + std::to_string(colour->width) + " x " +
                                    std::to_string(colour->height) + ", its depth image " +
                                    std::to_string(depth.width) + " x " +
                                    std::to_string(depth.height) +
                                    ": fusion needs colour registered to the depth camera");
      }
    }
    // The calibration's scale is for 16-bit units, float images are metres: one scale for the
    // whole sequence, fixed by the first frame's type.
    if (i == 0) {
      first_type = depth.type;
      if (!options.depth_scale && depth.type == PixelType::UInt16) {
        options.depth_scale = calibration.depth_scale;
      }
      out.volume = TsdfVolume(options);
    } else if (depth.type != first_type) {
      throw IoError(f.depth,
                    "is " + std::string(depth.type == PixelType::Float32 ? "float" : "16-bit") +
                        " depth, the first frame's is not: one depth type per sequence");
    }
    const double scale =
        options.depth_scale.value_or(depth.type == PixelType::Float32 ? 1.0 : 0.001);
    try {
      out.volume.integrate(depth, colour ? &*colour : nullptr, calibration.depth, poses[i]);
    } catch (const InvalidArgument& e) {
      if (e.option() == "camera_to_world") throw InvalidArgument("poses", e.what());
      throw IoError(e.option() == "colour" ? f.colour : f.depth, e.what());
    }
    out.frames.push_back({f.depth, poses[i], valid_depths(depth, scale, options.max_depth)});
    progress.update(double(i + 1) / double(frames.size()),
                    std::to_string(i + 1) + " of " + std::to_string(frames.size()) + " frames");
  }
  return out;
}

}  // namespace cloudforge
