// KinectFusion's loop: track each new frame against the model (or the last frame), fuse it at
// the pose found, and leave out the frames whose tracking fails.
#include <cmath>
#include <optional>

#include "cloudforge/core/error.hpp"
#include "cloudforge/rgbd/fusion.hpp"
#include "rgbd/frame_reader.hpp"

namespace cloudforge {

using rgbd::detail::FrameReader;
using rgbd::detail::LoadedFrame;

namespace {

// The odometry's view of a frame: depths up to the fusion's limit (4 m when it has none).
RgbdPyramid frame_pyramid(const LoadedFrame& f, const PinholeIntrinsics& k,
                          const RgbdTrackingOptions& o) {
  const RgbdFrameOptions frame_options{.depth_scale = f.scale,
                                       .max_depth = o.tsdf.max_depth > 0 ? o.tsdf.max_depth : 4.0};
  return make_rgbd_pyramid(
      make_rgbd_frame(f.depth, f.colour ? &*f.colour : nullptr, k, frame_options), o.pyramid);
}

// The model as the camera at `pose` sees it.
RgbdPyramid model_pyramid(const TsdfVolume& volume, const PinholeIntrinsics& k,
                          const Eigen::Isometry3d& pose, const RgbdTrackingOptions& o) {
  const double far = o.tsdf.max_depth > 0 ? o.tsdf.max_depth : 4.0;
  PointCloud cast = volume.raycast(k, pose, std::min(0.1, far / 2), far);
  // The pyramid's normals from the cast points track better than the TSDF gradient's, which
  // lean towards the views that made the volume (the bunny orbit: 4.8 mm RMS drift against
  // 7.1 mm with the gradient's).
  cast.normals.clear();
  return make_rgbd_pyramid(rgbd_frame_from_cloud(cast, k), o.pyramid);
}

// Odometry seeded by the last motion, then by none when that guess does not track.
OdometryResult track(const RgbdPyramid& source, const RgbdPyramid& target, OdometryOptions options,
                     const Eigen::Isometry3d& velocity) {
  options.initial = velocity;
  OdometryResult r = estimate_rgbd_odometry(source, target, options);
  if (r.tracked() || velocity.matrix().isIdentity(0)) return r;
  options.initial = Eigen::Isometry3d::Identity();
  OdometryResult still = estimate_rgbd_odometry(source, target, options);
  return still.tracked() ? still : r;
}

}  // namespace

RgbdFusion track_and_fuse_rgbd_frames(std::span<const RgbdFrameFiles> frames,
                                      const RgbdCalibration& calibration,
                                      const RgbdTrackingOptions& options,
                                      const Progress& progress) {
  if (options.odometry.photometric_weight > 0 &&
      std::any_of(frames.begin(), frames.end(), [](const auto& f) { return f.colour.empty(); })) {
    throw InvalidArgument("photometric_weight", "needs a colour image for every frame");
  }
  RgbdTrackingOptions o = options;
  FrameReader reader(frames, calibration, o.tsdf);
  RgbdFusion out{TsdfVolume(o.tsdf), {}};
  const PinholeIntrinsics& k = calibration.depth;
  Eigen::Isometry3d reference = o.first_pose;                  // the last fused frame's pose
  Eigen::Isometry3d velocity = Eigen::Isometry3d::Identity();  // its motion from the one before
  std::optional<RgbdPyramid> last_frame;                       // frame-to-frame's target
  for (std::size_t i = 0; i < frames.size(); ++i) {
    progress.check_cancelled();
    const LoadedFrame frame = reader.read(frames[i], i == 0);
    RgbdFrameReport report{.depth = frames[i].depth, .valid_pixels = reader.valid(frame)};
    if (i == 0 && report.valid_pixels == 0) {
      throw IoError(frames[i].depth,
                    "the first frame has no valid depth, and tracking starts the world at it: "
                    "leave it out (or check the depth scale and max_depth)");
    }
    if (i == 0) {
      out.volume = TsdfVolume(o.tsdf);  // with the sequence's depth scale
      report.camera_to_world = o.first_pose;
    }
    RgbdPyramid source = [&] {
      try {
        return frame_pyramid(frame, k, o);
      } catch (const InvalidArgument& e) {  // the frame's images, named
        throw IoError(e.option().starts_with("colour") ? frames[i].colour : frames[i].depth,
                      e.what());
      }
    }();
    if (i > 0) {
      const RgbdPyramid target = o.tracking == RgbdTracking::FrameToModel
                                     ? model_pyramid(out.volume, k, reference, o)
                                     : std::move(*last_frame);
      const OdometryResult r = track(source, target, o.odometry, velocity);
      report.status = r.status;
      report.reason = r.reason;
      report.fitness = r.fitness;
      report.rmse = r.rmse;
      if (r.tracked()) {
        velocity = r.transform;
        report.camera_to_world = reference * r.transform;
      } else {
        report.fused = false;
        report.camera_to_world = reference * velocity;  // where it would have been
        if (o.tracking == RgbdTracking::FrameToFrame) last_frame = target;
      }
    }
    if (report.fused) {
      reader.integrate(out.volume, frames[i], frame, report.camera_to_world, "first_pose");
      reference = report.camera_to_world;
      if (o.tracking == RgbdTracking::FrameToFrame) last_frame = std::move(source);
    }
    out.frames.push_back(std::move(report));
    rgbd::detail::report_progress(progress, i + 1, frames.size());
  }
  return out;
}

}  // namespace cloudforge
