// Pose errors against ground truth, up to the gauge a registration leaves free.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/stats/pose_error.hpp"

using namespace cloudforge;

namespace {

Eigen::Isometry3d pose(double degrees, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = Eigen::AngleAxisd(degrees * M_PI / 180, axis.normalized()).toRotationMatrix();
  p.translation() = t;
  return p;
}

std::vector<Eigen::Isometry3d> random_poses(std::size_t n) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3, 3);
  std::vector<Eigen::Isometry3d> out;
  for (std::size_t i = 0; i < n; ++i) {
    out.push_back(pose(u(rng) * 50, {u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}));
  }
  return out;
}

}  // namespace

TEST(PoseError, ExactPosesInAnotherWorldHaveNoError) {
  const std::vector<Eigen::Isometry3d> truth = random_poses(5);
  const Eigen::Isometry3d world = pose(70, {1, 2, 3}, {10, -4, 2});  // estimated -> true world
  std::vector<Eigen::Isometry3d> estimated;
  for (const auto& t : truth) estimated.push_back(world.inverse() * t);
  const PoseComparison c = compare_poses(estimated, truth);
  EXPECT_TRUE(c.gauge.isApprox(world, 1e-9));
  EXPECT_LT(c.max_rotation_deg, 1e-5);
  EXPECT_LT(c.max_translation, 1e-9);
}

TEST(PoseError, OneWrongScanIsMeasured) {
  const std::vector<Eigen::Isometry3d> truth = random_poses(2);
  // Scan 1 moved 0.1 m along its own x: with two scans the fit splits the error between them.
  std::vector<Eigen::Isometry3d> estimated = truth;
  estimated[1] = truth[1] * pose(0, {0, 0, 1}, {0.1, 0, 0});
  const PoseComparison c = compare_poses(estimated, truth);
  ASSERT_EQ(c.scans.size(), 2u);
  EXPECT_NEAR(c.scans[0].translation, 0.05, 1e-9);
  EXPECT_NEAR(c.scans[1].translation, 0.05, 1e-9);
  EXPECT_LT(c.max_rotation_deg, 1e-5);
  // A rotation error of 2 degrees on one of many scans stands out.
  std::vector<Eigen::Isometry3d> many = random_poses(9), turned = many;
  turned[4] = many[4] * pose(2, {0, 1, 0}, Eigen::Vector3d::Zero());
  const PoseComparison r = compare_poses(turned, many);
  EXPECT_GT(r.scans[4].rotation_deg, 1.5);
  EXPECT_NEAR(r.max_rotation_deg, r.scans[4].rotation_deg, 1e-12);
  for (std::size_t i = 0; i < 9; ++i) {
    if (i != 4) {
      EXPECT_LT(r.scans[i].rotation_deg, 0.5);
    }
  }
}

TEST(PoseError, CountsMustMatchAndPosesBeRigid) {
  const std::vector<Eigen::Isometry3d> three = random_poses(3), two = random_poses(2);
  EXPECT_THROW(compare_poses(three, two), InvalidArgument);
  EXPECT_THROW(compare_poses({}, {}), InvalidArgument);
  std::vector<Eigen::Isometry3d> scaled = two;
  scaled[0].linear() *= 2;
  EXPECT_THROW(compare_poses(scaled, two), InvalidArgument);
}
