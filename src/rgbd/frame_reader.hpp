#pragma once
// Reading a frame sequence's files: each depth (+ colour) image checked against the calibration
// and the sequence's first frame, errors naming the file at fault.
#include <optional>
#include <span>

#include "cloudforge/core/image.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/rgbd/fusion.hpp"

namespace cloudforge::rgbd::detail {

struct LoadedFrame {
  Image depth;
  std::optional<Image> colour;
  double scale = 0.001;  // metres per depth unit
};

// Holds what all frames share: the calibration, the colour decision and the depth scale (fixed
// by the first frame's type: the calibration's scale is for 16-bit units, float images are
// metres).
class FrameReader {
 public:
  // Checks `options` (as TsdfVolume does) and turns colour off when no frame has any.
  FrameReader(std::span<const RgbdFrameFiles> frames, const RgbdCalibration& calibration,
              TsdfOptions& options);
  // The frame's images; `first` fixes the sequence's depth type and scale (in `options`).
  LoadedFrame read(const RgbdFrameFiles& f, bool first);
  // Integrates the frame, naming its file when it is refused (a refused pose as `pose_name`).
  void integrate(TsdfVolume& volume, const RgbdFrameFiles& f, const LoadedFrame& frame,
                 const Eigen::Isometry3d& pose, const char* pose_name) const;
  std::size_t valid(const LoadedFrame& frame) const;  // pixels with a depth in range

 private:
  const RgbdCalibration& calibration_;
  TsdfOptions& options_;
  PixelType first_type_ = PixelType::UInt16;
};

void report_progress(const Progress& progress, std::size_t done, std::size_t total);

}  // namespace cloudforge::rgbd::detail
