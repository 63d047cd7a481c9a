// Frame files into a TSDF volume: each image read and checked against the calibration, then
// integrated at its pose (given, or tracked by odometry); errors name the file at fault.
#include "cloudforge/rgbd/fusion.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "cloudforge/core/error.hpp"
#include "rgbd/frame_reader.hpp"

namespace cloudforge {

using rgbd::detail::FrameReader;
using rgbd::detail::LoadedFrame;
using rgbd::detail::report_progress;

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

std::size_t RgbdFusion::lost() const {
  return static_cast<std::size_t>(
      std::count_if(frames.begin(), frames.end(), [](const auto& f) { return !f.fused; }));
}

RgbdFusion fuse_rgbd_frames(std::span<const RgbdFrameFiles> frames,
                            const RgbdCalibration& calibration,
                            std::span<const Eigen::Isometry3d> poses, TsdfOptions options,
                            const Progress& progress) {
  if (poses.size() != frames.size()) {
    throw InvalidArgument("poses", std::to_string(poses.size()) + " poses for " +
                                       std::to_string(frames.size()) + " frames");
  }
  FrameReader reader(frames, calibration, options);
  RgbdFusion out{TsdfVolume(options), {}};
  for (std::size_t i = 0; i < frames.size(); ++i) {
    progress.check_cancelled();
    const LoadedFrame frame = reader.read(frames[i], i == 0);
    if (i == 0) out.volume = TsdfVolume(options);  // with the sequence's depth scale
    reader.integrate(out.volume, frames[i], frame, poses[i], "poses");
    out.frames.push_back({.depth = frames[i].depth,
                          .camera_to_world = poses[i],
                          .valid_pixels = reader.valid(frame)});
    report_progress(progress, i + 1, frames.size());
  }
  return out;
}

}  // namespace cloudforge
