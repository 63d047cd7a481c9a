// Organized multi-plane segmentation: the floor and wall of the virtual range scanner's scene,
// and the table of a real stereo capture.
#include <gtest/gtest.h>

#include <algorithm>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/segmentation/organized_planes.hpp"
#include "cloudforge/segmentation/sample_consensus.hpp"
#include "cloudforge/synth/range_scanner.hpp"
#include "segmentation/sac_scenes.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

PointCloud scene_scan() {
  RangeScanOptions o;
  o.width = 320;
  o.height = 240;
  o.sensor_to_world = look_at({0.5, -4.0, 1.8}, {0, 0.5, 0.6});
  PointCloud c = scan_sample_scene(o);
  c.normals.clear();  // the segmentation estimates its own (integral-image normals)
  return c;
}

// The plane of `planes` whose normal is nearest `n`.
const OrganizedPlane* nearest(const OrganizedPlanesResult& r, const Eigen::Vector3d& n) {
  const OrganizedPlane* best = nullptr;
  double best_dot = -2;
  for (const auto& p : r.planes) {
    const double d =
        Eigen::Vector3d(p.coefficients[0], p.coefficients[1], p.coefficients[2]).dot(n);
    if (d > best_dot) best_dot = d, best = &p;
  }
  return best;
}

TEST(OrganizedPlanes, FindsTheFloorAndTheWallOfAScan) {
  const PointCloud cloud = scene_scan();
  const OrganizedPlanesResult r = segment_organized_planes(cloud, {});
  ASSERT_GE(r.planes.size(), 2u);
  const auto objects = cloud.extra.find("object")->as<std::uint8_t>();
  struct Truth {
    Eigen::Vector3d normal;
    double d;
    std::uint8_t object;
  };
  // Floor z = 0 (seen from above: normal +z); wall y = 3 (facing the sensor: -y).
  for (const Truth& t : {Truth{{0, 0, 1}, 0.0, 1}, Truth{{0, -1, 0}, 3.0, 2}}) {
    const OrganizedPlane* p = nearest(r, t.normal);
    ASSERT_NE(p, nullptr);
    const Eigen::Vector3d n(p->coefficients[0], p->coefficients[1], p->coefficients[2]);
    EXPECT_LT(test::axis_angle_deg(n, t.normal), 0.5);
    EXPECT_NEAR(p->coefficients[3], t.d, 0.01);
    const std::size_t right = static_cast<std::size_t>(
        std::count_if(p->inliers.begin(), p->inliers.end(),
                      [&](std::size_t i) { return objects[i] == t.object; }));
    EXPECT_GT(static_cast<double>(right), 0.99 * static_cast<double>(p->inliers.size()));
    const std::size_t all =
        static_cast<std::size_t>(std::count(objects.begin(), objects.end(), t.object));
    EXPECT_GT(static_cast<double>(p->inliers.size()), 0.8 * static_cast<double>(all));
    // Boundary pixels are inliers, and fewer than the region.
    EXPECT_TRUE(std::includes(p->inliers.begin(), p->inliers.end(), p->boundary.begin(),
                              p->boundary.end()));
    EXPECT_LT(p->boundary.size(), p->inliers.size() / 4);
    EXPECT_FALSE(p->boundary.empty());
  }
  // Labels agree with the planes' inliers.
  ASSERT_EQ(r.labels.size(), cloud.points.size());
  std::size_t labelled = 0;
  for (std::size_t k = 0; k < r.planes.size(); ++k) {
    for (std::size_t i : r.planes[k].inliers) EXPECT_EQ(r.labels[i], static_cast<int>(k));
    labelled += r.planes[k].inliers.size();
    if (k > 0) {
      EXPECT_LE(r.planes[k].inliers.size(), r.planes[k - 1].inliers.size());
    }
  }
  EXPECT_EQ(labelled, static_cast<std::size_t>(std::count_if(r.labels.begin(), r.labels.end(),
                                                             [](int l) { return l >= 0; })));
}

TEST(OrganizedPlanes, BadInput) {
  PointCloud flat;
  flat.points.assign(10, {0, 0, 1});
  EXPECT_THROW(segment_organized_planes(flat, {}), InvalidArgument);
  EXPECT_THROW(segment_organized_planes(PointCloud{}, {}), InvalidArgument);
  const PointCloud cloud = scene_scan();
  EXPECT_THROW(segment_organized_planes(cloud, {.min_inliers = 0}), InvalidArgument);
  EXPECT_THROW(segment_organized_planes(cloud, {.angular_threshold_deg = 0}), InvalidArgument);
  EXPECT_THROW(segment_organized_planes(cloud, {.distance_threshold = -1}), InvalidArgument);
  EXPECT_THROW(segment_organized_planes(cloud, {.max_curvature = 0}), InvalidArgument);
}

TEST(OrganizedPlanes, FindsTheTableOfTheStereoScene) {
  CLOUDFORGE_REQUIRE_DATA(path, "clouds/table_scene_mug_stereo_textured.pcd");
  const PointCloud cloud = read_point_cloud(path);
  const OrganizedPlanesResult r = segment_organized_planes(cloud, {});
  ASSERT_FALSE(r.planes.empty());
  const OrganizedPlane& table = r.planes[0];
  // The table is the scene's dominant plane: RANSAC's plane is the reference.
  const SacResult ransac = estimate_sample_consensus(cloud, {.distance_threshold = 0.01});
  const Eigen::Vector3d n(table.coefficients[0], table.coefficients[1], table.coefficients[2]);
  const Eigen::Vector3d m(ransac.coefficients[0], ransac.coefficients[1], ransac.coefficients[2]);
  EXPECT_LT(test::axis_angle_deg(n, m), 3.0);
  std::size_t near = 0;
  for (std::size_t i : table.inliers) {
    const double d = m.dot(cloud.points[i].cast<double>()) + ransac.coefficients[3];
    near += std::abs(d) < 0.02 ? 1 : 0;
  }
  EXPECT_GT(static_cast<double>(near), 0.95 * static_cast<double>(table.inliers.size()));
  EXPECT_GT(table.inliers.size(), ransac.inlier_count / 3);
}

}  // namespace
}  // namespace cloudforge
