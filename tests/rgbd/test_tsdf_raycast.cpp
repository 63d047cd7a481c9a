// Ray casting the fused sphere: the depths, normals and colours a camera sees of the volume
// against the analytic sphere, from the fused views and from views never integrated.
#include <gtest/gtest.h>

#include <cmath>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/rgbd/tsdf_volume.hpp"
#include "rgbd/sphere_scene.hpp"

using namespace cloudforge;
using namespace cloudforge::test;

namespace {

struct CastErrors {
  std::size_t hits = 0, misses = 0, expected = 0;
  double worst_radial = 0, normal_deg_sum = 0;
  std::size_t normals_over_15_deg = 0;
};

// Each pixel of the cast against the analytic render from the same pose.
CastErrors compare_with_sphere(const PointCloud& cast, const PinholeIntrinsics& k,
                               const Eigen::Isometry3d& pose) {
  const Image truth = render_sphere(k, pose);
  CastErrors e;
  for (std::uint32_t v = 0; v < k.height; ++v) {
    for (std::uint32_t u = 0; u < k.width; ++u) {
      const float z = truth.at<float>(u, v);
      const Eigen::Vector3f& p = cast.points[std::size_t(v) * k.width + u];
      // Rays that graze the silhouette may fairly miss: only those well inside are counted.
      const bool inside = z > 0 && truth.at<float>(std::min(u + 2, k.width - 1), v) > 0 &&
                          truth.at<float>(u >= 2 ? u - 2 : 0, v) > 0 &&
                          truth.at<float>(u, std::min(v + 2, k.height - 1)) > 0 &&
                          truth.at<float>(u, v >= 2 ? v - 2 : 0) > 0;
      if (!std::isfinite(p.x())) {
        e.misses += inside;
        e.expected += inside;
        continue;
      }
      ++e.hits;
      if (!inside) continue;
      ++e.expected;
      const Eigen::Vector3d world = pose * p.cast<double>();
      e.worst_radial = std::max(e.worst_radial, std::abs((world - kCentre).norm() - kRadius));
      const Eigen::Vector3d truth_normal =
          pose.linear().transpose() * (world - kCentre).normalized();
      const Eigen::Vector3f& n = cast.normals[std::size_t(v) * k.width + u];
      EXPECT_TRUE(std::isfinite(n.x())) << "pixel " << u << ", " << v;
      if (!std::isfinite(n.x())) continue;
      const double cosine = std::clamp(n.cast<double>().dot(truth_normal), -1.0, 1.0);
      const double degrees = std::acos(cosine) * 180 / M_PI;
      e.normal_deg_sum += degrees;
      e.normals_over_15_deg += degrees > 15;
    }
  }
  return e;
}

// The extracted mesh's bound (half a voxel and a millimetre) on the distance to the sphere; the
// normals are the projective TSDF's gradient, which leans towards the views that made it on
// slanted surfaces: a few degrees on average, rarely beyond 15.
void expect_accurate(const CastErrors& e) {
  EXPECT_LT(e.worst_radial, 0.006);
  EXPECT_LT(e.normal_deg_sum / double(e.expected), 5.0);                // 3.7 measured
  EXPECT_LT(double(e.normals_over_15_deg), 0.01 * double(e.expected));  // 0.2% measured
}

}  // namespace

TEST(TsdfRaycast, SeesTheSphereFromAFusedView) {
  const TsdfVolume volume = fused_sphere(sphere_options());
  const PinholeIntrinsics k = camera_intrinsics();
  const Eigen::Isometry3d pose = views_around()[0];
  const PointCloud cast = volume.raycast(k, pose, 0.1, 3.0);
  ASSERT_EQ(cast.width, k.width);
  ASSERT_EQ(cast.height, k.height);
  const CastErrors e = compare_with_sphere(cast, k, pose);
  ASSERT_GT(e.expected, 1000U);
  EXPECT_EQ(e.misses, 0U);
  expect_accurate(e);
  for (std::size_t i = 0; i < cast.size(); ++i) {
    if (std::isfinite(cast.points[i].x())) {
      EXPECT_EQ(cast.colors[i], kColour);
    }
  }
}

TEST(TsdfRaycast, SeesTheSphereFromAViewNeverIntegrated) {
  const TsdfVolume volume = fused_sphere(sphere_options());
  const PinholeIntrinsics k = camera_intrinsics();
  // Between the fused views, closer and rolled: a pose the tracker would predict.
  Eigen::Isometry3d pose = look_at(kCentre + Eigen::Vector3d(0.45, 0.3, -0.55));
  pose.linear() = pose.linear() * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).matrix();
  const CastErrors e = compare_with_sphere(volume.raycast(k, pose, 0.1, 3.0), k, pose);
  ASSERT_GT(e.expected, 1000U);
  EXPECT_EQ(e.misses, 0U);
  expect_accurate(e);
}

TEST(TsdfRaycast, EmptyVolumeAndRaysOutsideTheRangeSeeNothing) {
  const PinholeIntrinsics k = camera_intrinsics();
  const Eigen::Isometry3d pose = views_around()[0];
  const PointCloud empty = TsdfVolume(sphere_options()).raycast(k, pose, 0.1, 3.0);
  for (const Eigen::Vector3f& p : empty.points) EXPECT_FALSE(std::isfinite(p.x()));
  // The sphere lies 0.7-1.3 m away: a range that stops short of it sees nothing.
  const TsdfVolume volume = fused_sphere(sphere_options());
  const PointCloud short_range = volume.raycast(k, pose, 0.1, 0.6);
  for (const Eigen::Vector3f& p : short_range.points) EXPECT_FALSE(std::isfinite(p.x()));
}

TEST(TsdfRaycast, SameCastWhateverTheThreadCount) {
  const TsdfVolume volume = fused_sphere(sphere_options());
  const PinholeIntrinsics k = camera_intrinsics();
  const Eigen::Isometry3d pose = views_around()[5];
  const PointCloud many = volume.raycast(k, pose, 0.1, 3.0);
  set_thread_limit(1);
  const PointCloud one = volume.raycast(k, pose, 0.1, 3.0);
  set_thread_limit(0);
  EXPECT_TRUE(one.identical_to(many));
}

TEST(TsdfRaycast, BadArgumentsAreNamed) {
  const TsdfVolume volume(sphere_options());
  const PinholeIntrinsics k = camera_intrinsics();
  Eigen::Isometry3d sheared = Eigen::Isometry3d::Identity();
  sheared.matrix()(0, 1) = 0.5;
  EXPECT_THROW(
      {
        try {
          (void)volume.raycast(k, sheared, 0.1, 3.0);
        } catch (const InvalidArgument& e) {
          EXPECT_NE(std::string(e.what()).find("camera_to_world"), std::string::npos);
          throw;
        }
      },
      InvalidArgument);
  EXPECT_THROW((void)volume.raycast(k, Eigen::Isometry3d::Identity(), 0, 3.0), InvalidArgument);
  EXPECT_THROW((void)volume.raycast(k, Eigen::Isometry3d::Identity(), 2, 1), InvalidArgument);
  PinholeIntrinsics no_size = k;
  no_size.width = 0;
  EXPECT_THROW((void)volume.raycast(no_size, Eigen::Isometry3d::Identity(), 0.1, 3),
               InvalidArgument);
}
