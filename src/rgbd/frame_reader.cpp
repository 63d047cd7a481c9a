// Reading a frame sequence's files, checked one by one against the calibration and the first.
#include "rgbd/frame_reader.hpp"

#include <algorithm>
#include <cmath>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/image/image_io.hpp"

namespace cloudforge::rgbd::detail {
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

FrameReader::FrameReader(std::span<const RgbdFrameFiles> frames, const RgbdCalibration& calibration,
                         TsdfOptions& options)
    : calibration_(calibration), options_(options) {
  const bool with_colour =
      std::any_of(frames.begin(), frames.end(), [](const auto& f) { return !f.colour.empty(); });
  options_.with_color = options_.with_color && with_colour;
  (void)TsdfVolume(options_);  // options checked before any file is read
}

LoadedFrame FrameReader::read(const RgbdFrameFiles& f, bool first) {
  LoadedFrame out{read_image(f.depth, {.max_pixels = kMaxFramePixels}), std::nullopt, 0.001};
  const Image& depth = out.depth;
  if (depth.channels != 1 || depth.type == PixelType::UInt8) {
    throw IoError(f.depth,
                  "a depth image must be one channel of 16-bit units or 32-bit float metres");
  }
  const PinholeIntrinsics& k = calibration_.depth;
  if (k.width != 0 && (depth.width != k.width || depth.height != k.height)) {
    throw IoError(f.depth, "is " + std::to_string(depth.width) + " x " +
                               std::to_string(depth.height) + ", the depth intrinsics' " +
                               std::to_string(k.width) + " x " + std::to_string(k.height));
  }
  if (options_.with_color) {
    if (f.colour.empty()) throw IoError(f.depth, "this frame has no colour image, others do");
    out.colour = read_image(f.colour, {.max_pixels = kMaxFramePixels});
    if (out.colour->width != depth.width || out.colour->height != depth.height) {
      throw IoError(f.colour, "is " + std::to_string(out.colour->width) + " x " +
                                  std::to_string(out.colour->height) + ", its depth image " +
                                  std::to_string(depth.width) + " x " +
                                  std::to_string(depth.height) +
                                  ": fusion needs colour registered to the depth camera");
    }
  }
  // The calibration's scale is for 16-bit units, float images are metres: one scale for the
  // whole sequence, fixed by the first frame's type.
  if (first) {
    first_type_ = depth.type;
    if (!options_.depth_scale && depth.type == PixelType::UInt16) {
      options_.depth_scale = calibration_.depth_scale;
    }
  } else if (depth.type != first_type_) {
    throw IoError(f.depth, "is " +
                               std::string(depth.type == PixelType::Float32 ? "float" : "16-bit") +
                               " depth, the first frame's is not: one depth type per sequence");
  }
  out.scale = options_.depth_scale.value_or(depth.type == PixelType::Float32 ? 1.0 : 0.001);
  return out;
}

void FrameReader::integrate(TsdfVolume& volume, const RgbdFrameFiles& f, const LoadedFrame& frame,
                            const Eigen::Isometry3d& pose, const char* pose_name) const {
  try {
    volume.integrate(frame.depth, frame.colour ? &*frame.colour : nullptr, calibration_.depth,
                     pose);
  } catch (const InvalidArgument& e) {
    if (e.option() == "camera_to_world") throw InvalidArgument(pose_name, e.what());
    throw IoError(e.option() == "colour" ? f.colour : f.depth, e.what());
  }
}

std::size_t FrameReader::valid(const LoadedFrame& frame) const {
  return valid_depths(frame.depth, frame.scale, options_.max_depth);
}

void report_progress(const Progress& progress, std::size_t done, std::size_t total) {
  progress.update(double(done) / double(total),
                  std::to_string(done) + " of " + std::to_string(total) + " frames");
}

}  // namespace cloudforge::rgbd::detail
