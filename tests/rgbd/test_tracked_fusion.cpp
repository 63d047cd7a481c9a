// Tracked fusion against a known trajectory: the Stanford bunny at statue size (60 cm) rendered
// with Kinect noise from 60 cameras around it; the camera is tracked from the first frame alone.
#include <gtest/gtest.h>

#include <cmath>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/rgbd/fusion.hpp"
#include "cloudforge/rgbd/texture_projection.hpp"
#include "cloudforge/stats/compare.hpp"
#include "rgbd/trajectory_scene.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;
using namespace cloudforge::test;

namespace {

PinholeIntrinsics half_kinect() {
  return {.width = 320, .height = 240, .fx = 262.5, .fy = 262.5, .cx = 159.5, .cy = 119.5};
}

struct Scene {
  TriangleMesh mesh;
  std::vector<Eigen::Isometry3d> poses;
  std::vector<RgbdFrameFiles> frames;
  RgbdCalibration calibration;
};

Scene bunny_orbit(const std::string& bunny, const TempDir& dir, std::size_t frames) {
  Scene s;
  s.mesh = centred_and_scaled(read_mesh(bunny), 4.0f);
  s.calibration.depth = half_kinect();
  s.poses = orbit(Eigen::Vector3d::Zero(), 1.2, 0.4, frames);
  s.frames = write_trajectory_frames(s.mesh, s.calibration.depth, s.poses, dir.path().string(), 7);
  return s;
}

RgbdTrackingOptions orbit_options(const Scene& s) {
  RgbdTrackingOptions o;
  o.tsdf = {.voxel_length = 0.006, .sdf_trunc = 0.024, .max_depth = 3.0};
  o.first_pose = s.poses[0];
  return o;
}

// RMS camera position error over the fused frames (metres).
double trajectory_rmse(const RgbdFusion& fused, const std::vector<Eigen::Isometry3d>& truth) {
  double sum = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    sum += (fused.frames[i].camera_to_world.translation() - truth[i].translation()).squaredNorm();
  }
  return std::sqrt(sum / double(truth.size()));
}

// The faces some camera saw: what fusion can be asked to reconstruct.
TriangleMesh observed_part(const Scene& s) {
  std::vector<std::uint8_t> seen(s.mesh.triangles.size(), 0);
  for (const Eigen::Isometry3d& pose : s.poses) {
    const auto v = visible_faces(s.mesh, Camera{s.calibration.depth, pose});
    for (std::size_t f = 0; f < seen.size(); ++f) seen[f] |= v[f];
  }
  TriangleMesh out = s.mesh;
  out.triangles.clear();
  for (std::size_t f = 0; f < seen.size(); ++f) {
    if (seen[f]) out.triangles.push_back(s.mesh.triangles[f]);
  }
  return out;
}

double diagonal(const TriangleMesh& m) {
  Eigen::Vector3f lo = m.vertices[0], hi = lo;
  for (const Eigen::Vector3f& v : m.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return double((hi - lo).norm());
}

}  // namespace

TEST(TrackedFusion, FrameToModelBunnyOrbitWithinOnePercentOfTheDiagonal) {
  CLOUDFORGE_REQUIRE_DATA(bunny, "meshes/stanford-bunny.obj");
  TempDir dir;
  const Scene s = bunny_orbit(bunny, dir, 60);
  RgbdTrackingOptions o = orbit_options(s);
  o.tracking = RgbdTracking::FrameToModel;
  const RgbdFusion fused = track_and_fuse_rgbd_frames(s.frames, s.calibration, o);
  EXPECT_EQ(fused.lost(), 0u);
  const double ate = trajectory_rmse(fused, s.poses);
  const TriangleMesh mesh = fused.volume.extract_mesh();
  const TriangleMesh observed = observed_part(s);
  const Comparison c = compare_shapes({.mesh = &mesh}, {.mesh = &observed});
  const double diag = diagonal(s.mesh);
  std::printf(
      "trajectory RMSE %.2f mm, Chamfer %.2f mm (%.2f%% of the %.0f mm diagonal), "
      "F-score %.3f at %.1f mm\n",
      1e3 * ate, 1e3 * c.chamfer, 100 * c.chamfer / diag, 1e3 * diag, c.fscore, 1e3 * c.threshold);
  EXPECT_LT(c.chamfer, 0.01 * diag);
  EXPECT_LT(ate, 0.01);  // 4.8 mm measured, over a 7.5 m loop
  EXPECT_FALSE(mesh.vertex_colors.empty());
}

TEST(TrackedFusion, FrameToFrameTracksToo) {
  CLOUDFORGE_REQUIRE_DATA(bunny, "meshes/stanford-bunny.obj");
  TempDir dir;
  const Scene s = bunny_orbit(bunny, dir, 60);
  const RgbdTrackingOptions o = orbit_options(s);  // frame-to-frame, the default
  const RgbdFusion fused = track_and_fuse_rgbd_frames(s.frames, s.calibration, o);
  EXPECT_EQ(fused.lost(), 0u);
  std::printf("frame-to-frame trajectory RMSE %.2f mm\n", 1e3 * trajectory_rmse(fused, s.poses));
  EXPECT_LT(trajectory_rmse(fused, s.poses), 0.01);  // 3.2 mm measured
}

TEST(TrackedFusion, ALostFrameIsLeftOutAndSaid) {
  CLOUDFORGE_REQUIRE_DATA(bunny, "meshes/stanford-bunny.obj");
  TempDir dir;
  Scene s = bunny_orbit(bunny, dir, 60);
  s.frames.resize(8);
  s.poses.resize(8);
  // Frame 3 sees nothing (an empty depth image); frame 5 is a view from the far side.
  write_image(s.frames[3].depth, Image::make(320, 240, 1, PixelType::UInt16));
  s.frames[5] = s.frames.back();
  TempDir far;
  const Scene other = bunny_orbit(bunny, far, 2);  // its second frame is half a turn away
  s.frames[5] = other.frames[1];
  const RgbdFusion fused = track_and_fuse_rgbd_frames(s.frames, s.calibration, orbit_options(s));
  ASSERT_EQ(fused.frames.size(), 8u);
  EXPECT_FALSE(fused.frames[3].fused);
  EXPECT_EQ(fused.frames[3].status, TrackingStatus::NoValidDepth);
  EXPECT_FALSE(fused.frames[5].fused);
  EXPECT_FALSE(fused.frames[5].reason.empty());
  EXPECT_EQ(fused.lost(), 2u);
  for (std::size_t i : {1u, 2u, 4u, 6u, 7u}) {
    EXPECT_TRUE(fused.frames[i].fused) << i << ": " << fused.frames[i].reason;
    EXPECT_LT((fused.frames[i].camera_to_world.translation() - s.poses[i].translation()).norm(),
              0.01)
        << i;
  }
}

TEST(TrackedFusion, SameTrajectoryWhateverTheThreadCount) {
  CLOUDFORGE_REQUIRE_DATA(bunny, "meshes/stanford-bunny.obj");
  TempDir dir;
  Scene s = bunny_orbit(bunny, dir, 60);
  s.frames.resize(6);
  const RgbdFusion many = track_and_fuse_rgbd_frames(s.frames, s.calibration, orbit_options(s));
  set_thread_limit(1);
  const RgbdFusion one = track_and_fuse_rgbd_frames(s.frames, s.calibration, orbit_options(s));
  set_thread_limit(0);
  for (std::size_t i = 0; i < s.frames.size(); ++i) {
    EXPECT_TRUE(one.frames[i].camera_to_world.matrix() == many.frames[i].camera_to_world.matrix());
  }
  EXPECT_TRUE(one.volume.extract_mesh().identical_to(many.volume.extract_mesh()));
}

TEST(TrackedFusion, PhotometricTrackingNeedsColourForEveryFrame) {
  RgbdTrackingOptions o;
  o.odometry.photometric_weight = 0.05;
  const std::vector<RgbdFrameFiles> frames{{"a.png", ""}};
  EXPECT_THROW(track_and_fuse_rgbd_frames(frames, {}, o), InvalidArgument);
}
