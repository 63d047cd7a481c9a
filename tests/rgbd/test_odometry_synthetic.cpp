// RGB-D odometry against ground truth: exact ray-casts of analytic scenes from two known poses.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/rgbd/odometry.hpp"
#include "rgbd/rgbd_scene.hpp"

using namespace cloudforge;
using namespace cloudforge::test;

namespace {

Eigen::Isometry3d pose(const Eigen::Vector3d& axis, double angle_deg, const Eigen::Vector3d& t) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = Eigen::AngleAxisd(angle_deg * std::numbers::pi / 180, axis.normalized()).matrix();
  p.translation() = t;
  return p;
}

RgbdFrame frame_at(const RgbdScene& scene, const Eigen::Isometry3d& camera_to_world,
                   const PinholeIntrinsics& k = kinect_intrinsics()) {
  const RenderedFrame r = render(scene, k, camera_to_world);
  return make_rgbd_frame(r.depth, &r.colour, k, {.max_depth = 10});
}

// The target camera a few centimetres and degrees from the source at the origin.
const Eigen::Isometry3d kTargetPose = pose({0.3, -1, 0.2}, 2.0, {0.04, -0.02, 0.05});
// source -> target camera: target_to_world^-1 * source_to_world.
const Eigen::Isometry3d kTruth = kTargetPose.inverse();

}  // namespace

TEST(RgbdOdometry, BoxRoomPointToPlaneRecoversThePose) {
  const RgbdScene scene = box_room();
  const OdometryResult r = estimate_rgbd_odometry(frame_at(scene, Eigen::Isometry3d::Identity()),
                                                  frame_at(scene, kTargetPose));
  ASSERT_TRUE(r.tracked()) << r.reason;
  EXPECT_TRUE(r.converged);
  EXPECT_LT(translation_error(r.transform, kTruth), 1e-4);  // 0.1 mm
  EXPECT_LT(rotation_error_deg(r.transform, kTruth), 0.005);
  EXPECT_GT(r.fitness, 0.8);
  EXPECT_LT(r.rmse, 1e-4);
}

TEST(RgbdOdometry, BoxRoomHybridRecoversThePose) {
  const RgbdScene scene = box_room();
  const OdometryResult r =
      estimate_rgbd_odometry(frame_at(scene, Eigen::Isometry3d::Identity()),
                             frame_at(scene, kTargetPose), {.photometric_weight = 0.05});
  ASSERT_TRUE(r.tracked()) << r.reason;
  EXPECT_TRUE(r.converged);
  EXPECT_LT(translation_error(r.transform, kTruth), 1e-4);
  EXPECT_LT(rotation_error_deg(r.transform, kTruth), 0.005);
  EXPECT_LT(r.photometric_rmse, 0.01);
}

// A textured plane: point-to-plane cannot see a slide along it, the intensity term can.
TEST(RgbdOdometry, TexturedWallNeedsThePhotometricTerm) {
  const RgbdScene scene = textured_wall(1.5);
  const Eigen::Isometry3d target_pose = pose({0, 0, 1}, 1.0, {0.03, -0.02, 0.0});
  const Eigen::Isometry3d truth = target_pose.inverse();
  const RgbdFrame source = frame_at(scene, Eigen::Isometry3d::Identity());
  const RgbdFrame target = frame_at(scene, target_pose);
  const OdometryResult geometric = estimate_rgbd_odometry(source, target);
  EXPECT_EQ(geometric.status, TrackingStatus::Degenerate);
  EXPECT_NE(geometric.reason.find("condition"), std::string::npos);
  EXPECT_GT(translation_error(geometric.transform, truth), 0.02);  // it stayed where it started
  const OdometryResult hybrid =
      estimate_rgbd_odometry(source, target, {.photometric_weight = 0.05});
  ASSERT_TRUE(hybrid.tracked()) << hybrid.reason;
  EXPECT_LT(translation_error(hybrid.transform, truth), 1e-3);
  EXPECT_LT(rotation_error_deg(hybrid.transform, truth), 0.02);
}

// A target built from an organized cloud with its own normals, as a TSDF ray-cast gives.
TEST(RgbdOdometry, TracksAgainstACloudTarget) {
  const RgbdScene scene = box_room();
  const PinholeIntrinsics k = kinect_intrinsics(320, 240);
  const RgbdFrame target_frame = frame_at(scene, kTargetPose, k);
  PointCloud cloud;
  cloud.width = k.width;
  cloud.height = k.height;
  for (std::uint32_t v = 0; v < k.height; ++v) {
    for (std::uint32_t u = 0; u < k.width; ++u) {
      const float z = target_frame.depth[v * k.width + u];
      cloud.points.push_back(k.unproject(u, v, z).cast<float>());
      cloud.intensity.push_back(target_frame.intensity[v * k.width + u]);
    }
  }
  // Normals from the pyramid of the depth frame, flipped: the frame turns them to the camera.
  const RgbdPyramid reference = make_rgbd_pyramid(target_frame, {.levels = 1});
  for (const Eigen::Vector3f& n : reference.levels[0].normals) cloud.normals.push_back(-n);
  const RgbdFrame target = rgbd_frame_from_cloud(cloud, k);
  ASSERT_EQ(target.normals.size(), cloud.points.size());
  const OdometryResult r =
      estimate_rgbd_odometry(frame_at(scene, Eigen::Isometry3d::Identity(), k), target,
                             {.photometric_weight = 0.05, .min_correspondences = 500});
  ASSERT_TRUE(r.tracked()) << r.reason;
  EXPECT_LT(translation_error(r.transform, kTruth), 2e-4);
  EXPECT_LT(rotation_error_deg(r.transform, kTruth), 0.01);
}

TEST(RgbdOdometry, RobustKernelsIgnoreAMovingObject) {
  const RgbdScene scene = box_room();
  RgbdScene moved = scene;  // one sphere moved 15 cm between the frames
  moved.spheres[0].centre += Eigen::Vector3d(0.15, 0, 0);
  const RgbdFrame source = frame_at(scene, Eigen::Isometry3d::Identity());
  const RgbdFrame target = frame_at(moved, kTargetPose);
  // Plain least squares is pulled 3.4 mm off by the sphere.
  const OdometryResult plain = estimate_rgbd_odometry(source, target);
  EXPECT_GT(translation_error(plain.transform, kTruth), 1e-3);
  for (OdometryKernel kernel : {OdometryKernel::Huber, OdometryKernel::Tukey}) {
    const OdometryResult r =
        estimate_rgbd_odometry(source, target, {.kernel = kernel, .geometric_kernel_scale = 0.005});
    ASSERT_TRUE(r.tracked()) << r.reason;
    EXPECT_LT(translation_error(r.transform, kTruth), 5e-4) << int(kernel);
    EXPECT_LT(rotation_error_deg(r.transform, kTruth), 0.02) << int(kernel);
  }
}

TEST(RgbdOdometry, NonOverlappingFramesAreLost) {
  const RgbdScene scene = box_room();
  // The target camera looks back at the rear wall: nothing it sees is where the source's is.
  const OdometryResult r =
      estimate_rgbd_odometry(frame_at(scene, Eigen::Isometry3d::Identity()),
                             frame_at(scene, pose({0, 1, 0}, 180, {0, 0, 0.5})));
  EXPECT_FALSE(r.tracked());
  EXPECT_TRUE(r.status == TrackingStatus::TooFewCorrespondences ||
              r.status == TrackingStatus::LowFitness)
      << r.reason;
  EXPECT_FALSE(r.reason.empty());
}

TEST(RgbdOdometry, EmptyFrameIsLost) {
  const RgbdScene scene = box_room();
  const RgbdFrame full = frame_at(scene, Eigen::Isometry3d::Identity());
  RgbdFrame empty = full;
  std::fill(empty.depth.begin(), empty.depth.end(), std::numeric_limits<float>::quiet_NaN());
  const OdometryResult a = estimate_rgbd_odometry(empty, full);
  EXPECT_EQ(a.status, TrackingStatus::NoValidDepth);
  EXPECT_NE(a.reason.find("source"), std::string::npos);
  const OdometryResult b = estimate_rgbd_odometry(full, empty);
  EXPECT_EQ(b.status, TrackingStatus::NoValidDepth);
  EXPECT_NE(b.reason.find("target"), std::string::npos);
}

TEST(RgbdOdometry, MotionBeyondTheBoundIsLost) {
  const RgbdScene scene = box_room();
  const OdometryResult r =
      estimate_rgbd_odometry(frame_at(scene, Eigen::Isometry3d::Identity()),
                             frame_at(scene, kTargetPose), {.max_translation = 0.03});
  EXPECT_EQ(r.status, TrackingStatus::ExcessiveMotion) << r.reason;
  EXPECT_LT(translation_error(r.transform, kTruth), 1e-4);  // the estimate itself is still good
}

TEST(RgbdOdometry, InitialGuessSeedsALargeMotion) {
  const RgbdScene scene = box_room();
  const Eigen::Isometry3d far_pose = pose({0.2, 1, 0}, 8.0, {0.25, 0.05, 0.15});
  const Eigen::Isometry3d truth = far_pose.inverse();
  const RgbdFrame source = frame_at(scene, Eigen::Isometry3d::Identity());
  const RgbdFrame target = frame_at(scene, far_pose);
  // Seeded 2 cm and 1 degree off the truth (as a previous frame's motion would be).
  const Eigen::Isometry3d guess = pose({1, 0, 0}, 1.0, {0.02, 0, 0}) * truth;
  const OdometryResult r = estimate_rgbd_odometry(source, target, {.initial = guess});
  ASSERT_TRUE(r.tracked()) << r.reason;
  EXPECT_LT(translation_error(r.transform, truth), 1e-4);
  EXPECT_LT(rotation_error_deg(r.transform, truth), 0.005);
}

TEST(RgbdOdometry, SameBitsWhateverTheThreadCount) {
  const RgbdScene scene = box_room();
  const RgbdFrame source = frame_at(scene, Eigen::Isometry3d::Identity());
  const RgbdFrame target = frame_at(scene, kTargetPose);
  const OdometryOptions options{.photometric_weight = 0.05, .kernel = OdometryKernel::Huber};
  const std::size_t before = thread_limit();
  set_thread_limit(1);
  const OdometryResult one = estimate_rgbd_odometry(source, target, options);
  set_thread_limit(4);
  const OdometryResult four = estimate_rgbd_odometry(source, target, options);
  set_thread_limit(before);
  EXPECT_TRUE(one.transform.matrix() == four.transform.matrix());
  EXPECT_EQ(one.correspondences, four.correspondences);
  EXPECT_EQ(one.rmse, four.rmse);
  EXPECT_TRUE(one.information == four.information);
}

// A -> B and B -> A are each other's inverse.
TEST(RgbdOdometry, ReverseDirectionGivesTheInverse) {
  const RgbdScene scene = box_room();
  const RgbdFrame a = frame_at(scene, Eigen::Isometry3d::Identity());
  const RgbdFrame b = frame_at(scene, kTargetPose);
  const OdometryResult ab = estimate_rgbd_odometry(a, b), ba = estimate_rgbd_odometry(b, a);
  ASSERT_TRUE(ab.tracked() && ba.tracked());
  EXPECT_LT(translation_error(ab.transform * ba.transform, Eigen::Isometry3d::Identity()), 1e-4);
  EXPECT_LT(rotation_error_deg(ab.transform * ba.transform, Eigen::Isometry3d::Identity()), 0.005);
}
