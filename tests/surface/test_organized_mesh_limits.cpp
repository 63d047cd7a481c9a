// organized_fast_mesh's limits on a box face in front of a wall: each limit on its own removes
// exactly the faces across the depth step, the edge limit grows with depth as a, b and c say, and
// the viewpoint follows the sensor pose (unless that pose puts the points behind the sensor).
#include <cmath>

#include <gtest/gtest.h>

#include "cloudforge/surface/organized_mesh.hpp"
#include "surface/organized_scenes.hpp"

namespace cloudforge {
namespace {

constexpr std::uint32_t kW = 640, kH = 480;
constexpr std::size_t kQuads = (kW - 1) * (kH - 1);
const OrganizedMeshOptions kNoLimits{.shadow_angle_deg = 0};

// Every face's normal points towards the sensor at the origin.
void expect_facing_sensor(const TriangleMesh& m) {
  std::size_t away = 0;
  for (const Triangle& f : m.triangles) {
    const Eigen::Vector3f n =
        (m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]);
    away += n.dot(-m.vertices[f[0]]) <= 0;
  }
  EXPECT_EQ(away, 0U);
}

// Faces with corners on both depths.
std::size_t faces_across(const OrganizedMeshResult& r) {
  std::size_t n = 0;
  for (const Triangle& f : r.mesh.triangles) {
    const float z0 = r.mesh.vertices[f[0]].z();
    n += z0 != r.mesh.vertices[f[1]].z() || z0 != r.mesh.vertices[f[2]].z();
  }
  return n;
}

TEST(OrganizedMesh, EachLimitOnItsOwnRemovesTheFacesAcrossADepthStep) {
  const PointCloud cloud = test::box_in_front_of_wall();
  const auto none = organized_fast_mesh(cloud, kNoLimits);
  EXPECT_EQ(none.mesh.triangles.size(), 2 * kQuads);
  // Without limits they exist: both faces of each quad straddling a side of the outline, one of
  // each corner quad (its cut joins the three wall pixels).
  EXPECT_EQ(faces_across(none), 2 * (2 * 149 + 2 * 199) + 4);

  const auto shadow = organized_fast_mesh(cloud, {.shadow_angle_deg = 15});
  const auto length = organized_fast_mesh(cloud, {.max_edge_length = 0.05, .shadow_angle_deg = 0});
  for (const auto* r : {&shadow, &length}) {
    EXPECT_EQ(faces_across(*r), 0U);
    EXPECT_EQ(r->mesh.triangles.size(), none.mesh.triangles.size() - faces_across(none));
    expect_facing_sensor(r->mesh);
  }
  EXPECT_EQ(shadow.too_long, 0U);
  EXPECT_EQ(shadow.at_grazing_angle, faces_across(none));
  EXPECT_EQ(length.too_long, faces_across(none));
  EXPECT_EQ(length.at_grazing_angle, 0U);
}

TEST(OrganizedMesh, EdgeLengthLimitGrowsWithDepthAsABAndCSay) {
  // Pixel spacing: 1.90 mm (2.69 mm diagonally) on the box at z = 1, twice that on the wall.
  const PointCloud cloud = test::box_in_front_of_wall();
  const std::size_t box_faces = 2 * 199 * 149;
  const auto none = organized_fast_mesh(cloud, kNoLimits);
  const std::size_t same_depth = none.mesh.triangles.size() - faces_across(none);
  const auto count = [&](double a, double b, double c) {
    return organized_fast_mesh(cloud, {.max_edge_length = a,
                                       .max_edge_length_per_depth = b,
                                       .max_edge_length_per_depth2 = c,
                                       .shadow_angle_deg = 0})
        .mesh.triangles.size();
  };
  EXPECT_EQ(count(0.003, 0, 0), box_faces);                // 3 mm: the box only
  EXPECT_EQ(count(0, 0.003, 0), same_depth);               // 3 mm/m: 3 mm on the box, 6 on the wall
  EXPECT_EQ(count(0, 0, 0.0015), same_depth - box_faces);  // 1.5 mm, 6 mm: the wall only
}

TEST(OrganizedMesh, SensorPoseMovesTheViewpointWithTheCloud) {
  const PointCloud cloud = test::box_in_front_of_wall();
  PointCloud moved = cloud;
  const Eigen::Isometry3f pose(Eigen::Translation3f(1, -2, 3) *
                               Eigen::AngleAxisf(0.8f, Eigen::Vector3f(1, 2, -1).normalized()));
  for (auto& p : moved.points) p = pose * p;
  moved.sensor_pose = pose;
  // Right cuts: the adaptive cut's ties on these flat faces would fall either way after rounding.
  constexpr auto kRight = OrganizedTriangulation::RightCut;
  for (const OrganizedMeshOptions& o :
       {OrganizedMeshOptions{.triangulation = kRight, .shadow_angle_deg = 15},
        {.triangulation = kRight, .max_edge_length = 0.05, .shadow_angle_deg = 0}}) {
    EXPECT_EQ(organized_fast_mesh(moved, o).mesh.triangles,
              organized_fast_mesh(cloud, o).mesh.triangles);
  }
}

TEST(OrganizedMesh, IgnoresAPoseThatPutsThePointsBehindTheSensor) {
  // PCL's RGB-D and stereo files carry VIEWPOINT 0 0 0 0 1 0 0 (a half turn about x) with points
  // in the camera frame: taken at its word, every depth would be negative.
  PointCloud cloud = test::box_in_front_of_wall();
  const OrganizedMeshOptions o{.max_edge_length_per_depth = 0.003, .shadow_angle_deg = 0};
  const auto plain = organized_fast_mesh(cloud, o);
  cloud.sensor_pose = Eigen::Isometry3f(Eigen::AngleAxisf(float(M_PI), Eigen::Vector3f::UnitX()));
  const auto turned = organized_fast_mesh(cloud, o);
  EXPECT_EQ(turned.mesh.triangles, plain.mesh.triangles);
  EXPECT_EQ(plain.mesh.triangles.size(), 2 * kQuads - 2 * (2 * 149 + 2 * 199) - 4);
}

}  // namespace
}  // namespace cloudforge
