// Point-to-mesh distances at known offsets from a plane and a cube, their summary, surface
// sampling (on the mesh, area-proportional, deterministic) and the chamfer measure.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/obj/obj.hpp"
#include "cloudforge/stats/mesh_distance.hpp"
#include "cloudforge/synth/mesh_sampling.hpp"
#include "support/meshes.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

namespace {

PointCloud cloud_of(std::vector<Eigen::Vector3f> points) {
  PointCloud c;
  c.points = std::move(points);
  c.set_unorganized();
  return c;
}

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();

}  // namespace

TEST(MeshDistance, PointsAtKnownOffsetsFromAPlane) {
  const TriangleMesh plane = test::square_grid_mesh(1.0f, 4);  // [-1, 1]^2 in z = 0
  const PointCloud c = cloud_of({{0.3f, -0.2f, 0.25f},
                                 {-0.7f, 0.9f, -0.5f},
                                 {1.5f, 0.2f, 0.3f},    // beyond the edge x = 1
                                 {-2.0f, -3.0f, 0.0f},  // beyond the corner (-1, -1)
                                 {kNan, 0.0f, 0.0f},
                                 {0.0f, 0.0f, 0.0f}});
  const std::vector<double> d = point_to_mesh_distances(c, plane);
  ASSERT_EQ(d.size(), 6u);
  EXPECT_NEAR(d[0], 0.25, 1e-7);
  EXPECT_NEAR(d[1], 0.5, 1e-7);
  EXPECT_NEAR(d[2], std::sqrt(0.25 + 0.09), 1e-7);
  EXPECT_NEAR(d[3], std::sqrt(1.0 + 4.0), 1e-6);
  EXPECT_TRUE(std::isnan(d[4]));
  EXPECT_EQ(d[5], 0.0);
  // A shifted cloud is measured at its true coordinates.
  PointCloud shifted = cloud_of({{-9.8f, 0.1f, 0.4f}});
  shifted.origin = {10, 0, 0};
  EXPECT_NEAR(point_to_mesh_distances(shifted, plane)[0], 0.4, 1e-6);
}

TEST(MeshDistance, PointsInsideAndOutsideACube) {
  const TriangleMesh cube = test::box_mesh({-0.5f, -0.5f, -0.5f}, {0.5f, 0.5f, 0.5f});
  const TriangleBvh bvh(cube);
  const PointCloud c = cloud_of({{0, 0, 0},
                                 {0.3f, 0, 0.1f},
                                 {0.5f + 0.125f, 0.1f, 0.2f},
                                 {0.1f, -0.5f - 2.0f, 0.4f},
                                 {0.75f, 0.75f, 0.0f}});
  const std::vector<double> d = point_to_mesh_distances(c, bvh);
  EXPECT_NEAR(d[0], 0.5, 1e-7);
  EXPECT_NEAR(d[1], 0.2, 1e-7);
  EXPECT_NEAR(d[2], 0.125, 1e-7);
  EXPECT_NEAR(d[3], 2.0, 1e-7);
  EXPECT_NEAR(d[4], std::sqrt(2 * 0.25 * 0.25), 1e-7);  // nearest to the vertical edge
}

TEST(MeshDistance, SummaryStatistics) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> d = {4, nan, 1, 3, 2};
  const DistanceSummary s = summarize_distances(d);
  EXPECT_EQ(s.count, 4u);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.rms, std::sqrt(30.0 / 4));
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.p95, 3.85);  // position 0.95 * 3 = 2.85 between 3 and 4
  EXPECT_DOUBLE_EQ(s.max, 4);
  EXPECT_EQ(summarize_distances(std::vector<double>{nan}).count, 0u);
  EXPECT_DOUBLE_EQ(summarize_distances(std::vector<double>{7}).p95, 7);
}

TEST(MeshSampling, SamplesLieOnTheMeshWithItsNormals) {
  const TriangleMesh sphere = test::icosphere(2, 0.8f);
  const PointCloud s = sample_mesh_surface(sphere, 5000, 3);
  ASSERT_EQ(s.size(), 5000u);
  ASSERT_EQ(s.normals.size(), 5000u);
  const Attribute* triangle = s.extra.find("triangle");
  ASSERT_NE(triangle, nullptr);
  const DistanceSummary d = summarize_distances(point_to_mesh_distances(s, sphere));
  EXPECT_LT(d.max, 1e-6);
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Triangle& f = sphere.triangles[static_cast<std::size_t>(triangle->get(i))];
    const Eigen::Vector3f n = (sphere.vertices[f[1]] - sphere.vertices[f[0]])
                                  .cross(sphere.vertices[f[2]] - sphere.vertices[f[0]])
                                  .normalized();
    ASSERT_NEAR(s.normals[i].dot(n), 1.0f, 1e-5f);
    ASSERT_GT(s.normals[i].dot(s.points[i]), 0.0f);  // outward
  }
}

TEST(MeshSampling, BunnySamplesLieOnTheBunny) {
  CLOUDFORGE_REQUIRE_DATA(path, "meshes/stanford-bunny.obj");
  const TriangleMesh bunny = read_obj(path);
  const PointCloud s = sample_mesh_surface(bunny, 20000, 1);
  EXPECT_LT(summarize_distances(point_to_mesh_distances(s, bunny)).max, 1e-7);
}

TEST(MeshSampling, DensityIsProportionalToArea) {
  // Faces of the 1 x 2 x 4 box: z faces 2, y faces 4, x faces 8 (of 28).
  const TriangleMesh box = test::box_mesh({0, 0, 0}, {1, 2, 4});
  const std::size_t n = 56000;
  const PointCloud s = sample_mesh_surface(box, n, 9);
  const Attribute* triangle = s.extra.find("triangle");
  std::size_t per_face[6] = {}, low_quarter = 0, on_x_high = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const int face = static_cast<int>(triangle->get(i)) / 2;
    ++per_face[face];
    if (face == 5) ++on_x_high, low_quarter += s.points[i].z() < 1.0f;
  }
  const double area[6] = {2, 2, 4, 4, 8, 8};
  for (int f = 0; f < 6; ++f) {
    const double p = area[f] / 28, expected = p * double(n), sd = std::sqrt(expected * (1 - p));
    EXPECT_NEAR(static_cast<double>(per_face[f]), expected, 5 * sd) << "face " << f;
  }
  // Uniform inside the face too (across its two triangles): z < 1 is a quarter of it.
  const double face_n = static_cast<double>(on_x_high);
  EXPECT_NEAR(static_cast<double>(low_quarter), 0.25 * face_n, 5 * std::sqrt(face_n * 0.1875));
}

TEST(MeshSampling, DeterministicAndRefusesMeshesWithoutArea) {
  const TriangleMesh sphere = test::icosphere(2, 1.0f);
  set_thread_limit(1);
  const PointCloud a = sample_mesh_surface(sphere, 10000, 5);
  set_thread_limit(0);
  EXPECT_TRUE(sample_mesh_surface(sphere, 10000, 5).identical_to(a));
  EXPECT_FALSE(sample_mesh_surface(sphere, 10000, 6).identical_to(a));
  EXPECT_TRUE(sample_mesh_surface(sphere, 0, 5).empty());
  TriangleMesh flat;
  flat.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  flat.triangles = {{0, 1, 2}};
  EXPECT_THROW(sample_mesh_surface(flat, 10, 1), InvalidArgument);
  flat.triangles = {{0, 1, 3}};
  EXPECT_THROW(sample_mesh_surface(flat, 10, 1), InvalidArgument);
}

TEST(MeshDistance, ChamferSeesOffsetsAndMissingSurface) {
  const TriangleMesh plane = test::square_grid_mesh(1.0f, 2);
  PointCloud lifted = sample_mesh_surface(plane, 40000, 2);
  for (auto& p : lifted.points) p.z() += 0.01f;
  const ChamferResult r = chamfer_to_mesh(lifted, plane, {.mesh_samples = 20000});
  EXPECT_EQ(r.points, 40000u);
  EXPECT_NEAR(r.cloud_to_mesh, 0.01, 1e-6);
  EXPECT_GT(r.mesh_to_cloud, 0.01);
  EXPECT_LT(r.mesh_to_cloud, 0.02);  // spacing ~ 2 / sqrt(40000) = 0.01
  EXPECT_DOUBLE_EQ(r.chamfer, 0.5 * (r.cloud_to_mesh + r.mesh_to_cloud));
  // Half the square: on the surface, yet half of the surface is missing (mean 0.5 there).
  PointCloud half;
  for (const auto& p : sample_mesh_surface(plane, 20000, 4).points) {
    if (p.x() < 0) half.points.push_back(p);
  }
  half.set_unorganized();
  const ChamferResult h = chamfer_to_mesh(half, plane);
  EXPECT_LT(h.cloud_to_mesh, 1e-7);
  EXPECT_NEAR(h.mesh_to_cloud, 0.25, 0.02);
  set_thread_limit(1);
  const ChamferResult one = chamfer_to_mesh(half, plane);
  set_thread_limit(0);
  EXPECT_EQ(one.chamfer, h.chamfer);

  EXPECT_THROW(chamfer_to_mesh(cloud_of({{kNan, 0, 0}}), plane), InvalidArgument);
  EXPECT_THROW(chamfer_to_mesh(lifted, plane, {.mesh_samples = 0}), InvalidArgument);
}
