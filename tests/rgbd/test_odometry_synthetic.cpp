// RGB-D odometry against ground truth: exact ray-casts of analytic scenes from two known poses.
#include <gtest/gtest.h>

#include <cmath>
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
  std::printf("p2p: %g mm %g deg it %zu fit %g rmse %g cond %g\n",
              1e3 * translation_error(r.transform, kTruth), rotation_error_deg(r.transform, kTruth),
              r.iterations, r.fitness, r.rmse, r.condition);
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
  std::printf("hybrid: %g mm %g deg it %zu fit %g rmse %g prmse %g cond %g\n",
              1e3 * translation_error(r.transform, kTruth), rotation_error_deg(r.transform, kTruth),
              r.iterations, r.fitness, r.rmse, r.photometric_rmse, r.condition);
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
  std::printf("wall p2p: %g mm %g deg cond %g %s\n",
              1e3 * translation_error(geometric.transform, truth),
              rotation_error_deg(geometric.transform, truth), geometric.condition,
              geometric.reason.c_str());
  EXPECT_EQ(geometric.status, TrackingStatus::Degenerate);
  EXPECT_NE(geometric.reason.find("condition"), std::string::npos);
  EXPECT_GT(translation_error(geometric.transform, truth), 0.02);  // it stayed where it started
  const OdometryResult hybrid =
      estimate_rgbd_odometry(source, target, {.photometric_weight = 0.05});
  std::printf("wall hybrid: %g mm %g deg cond %g it %zu\n",
              1e3 * translation_error(hybrid.transform, truth),
              rotation_error_deg(hybrid.transform, truth), hybrid.condition, hybrid.iterations);
  ASSERT_TRUE(hybrid.tracked()) << hybrid.reason;
  EXPECT_LT(translation_error(hybrid.transform, truth), 1e-3);
  EXPECT_LT(rotation_error_deg(hybrid.transform, truth), 0.02);
}
