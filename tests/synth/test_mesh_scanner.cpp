// The mesh scanner against closed forms: a cube (slab test per pixel, exact faces and normals),
// an icosphere (the sphere within facet error), the Stanford bunny (every point on the mesh
// within the noise), thread independence, and the orbit of viewpoints.
#include <cmath>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/obj/obj.hpp"
#include "cloudforge/search/triangle_bvh.hpp"
#include "cloudforge/synth/mesh_scanner.hpp"
#include "support/meshes.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;
using Eigen::Vector3d;

namespace {

// Entry t of the ray into the box [-h, h]^3 (slab method), or -1 when it misses.
double slab_entry(const Vector3d& o, const Vector3d& d, double h) {
  double t0 = 0, t1 = 1e30;
  for (int a = 0; a < 3; ++a) {
    double ta = (-h - o[a]) / d[a], tb = (h - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta), t1 = std::min(t1, tb);
  }
  return t0 <= t1 ? t0 : -1;
}

RangeScanOptions small_scan(const Vector3d& eye) {
  RangeScanOptions o;
  o.width = 160;
  o.height = 120;
  o.horizontal_fov_deg = 60;
  o.noise_sigma = 0;
  o.sensor_to_world = look_at(eye, Vector3d::Zero());
  return o;
}

}  // namespace

TEST(MeshScanner, CubeScanMatchesTheSlabTestPixelForPixel) {
  TriangleMesh cube = test::box_mesh({-0.5f, -0.5f, -0.5f}, {0.5f, 0.5f, 0.5f});
  cube.vertex_colors.assign(8, Rgb8{200, 10, 30});
  const RangeScanOptions o = small_scan({2.0, -2.5, 1.5});
  const PointCloud c = scan_mesh(cube, o);
  ASSERT_EQ(c.width, 160u);
  ASSERT_EQ(c.height, 120u);
  ASSERT_EQ(c.size(), 160u * 120u);
  EXPECT_TRUE(c.sensor_pose.isApprox(o.sensor_to_world.cast<float>()));
  const Attribute* triangle = c.extra.find("triangle");
  ASSERT_NE(triangle, nullptr);
  // The scanner's own pixel -> ray mapping, rebuilt from the options.
  const double f = 0.5 * o.width / std::tan(0.5 * o.horizontal_fov_deg * M_PI / 180.0);
  const Vector3d eye = o.sensor_to_world.translation();
  std::size_t expected_misses = 0, misses = 0;
  for (std::uint32_t v = 0; v < o.height; ++v) {
    for (std::uint32_t u = 0; u < o.width; ++u) {
      const std::size_t i = std::size_t(v) * o.width + u;
      const Vector3d d =
          (o.sensor_to_world.linear() * Vector3d((u - 79.5) / f, (v - 59.5) / f, 1)).normalized();
      const double t = slab_entry(eye, d, 0.5);
      expected_misses += t < 0;
      if (!is_finite(c.points[i])) {
        ++misses;
        EXPECT_LT(t, 0) << "pixel " << i << " should hit";
        EXPECT_EQ(triangle->get(i), -1.0);
        continue;
      }
      ASSERT_GE(t, 0) << "pixel " << i << " should miss";
      const Vector3d p = c.points[i].cast<double>();
      EXPECT_LT((p - (eye + t * d)).norm(), 1e-5);
      // The normal is the outward axis of the face hit: the coordinate at +-0.5.
      Eigen::Index axis;
      p.cwiseAbs().maxCoeff(&axis);
      Vector3d n = Vector3d::Zero();
      n[axis] = p[axis] > 0 ? 1 : -1;
      if (std::abs(std::abs(p[axis]) - 0.5) < 1e-6 &&
          (p.cwiseAbs().array() > 0.4999).count() == 1) {
        EXPECT_TRUE(c.normals[i].cast<double>().isApprox(n, 1e-6)) << "pixel " << i;
        // box_mesh's faces: z low, z high, y low, y high, x low, x high; two triangles each.
        EXPECT_EQ(static_cast<int>(triangle->get(i)) / 2, (2 - axis) * 2 + (p[axis] > 0 ? 1 : 0))
            << "pixel " << i;
      }
      EXPECT_GT(c.intensity[i], 0.0f);
      EXPECT_EQ(c.colors[i], (Rgb8{200, 10, 30}));
    }
  }
  EXPECT_EQ(misses, expected_misses);
  EXPECT_GT(misses, 1000u);
  EXPECT_LT(misses, c.size() - 1000);
}

TEST(MeshScanner, NoisyScanOfASphereStaysOnItAndHasItsNormals) {
  const TriangleMesh sphere = test::icosphere(4, 1.0f);  // facets sag at most ~1.2e-3
  RangeScanOptions o = small_scan({0.5, -3.0, 1.0});
  o.noise_sigma = 0.002;
  const PointCloud c = scan_mesh(sphere, o);
  std::size_t valid = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!is_finite(c.points[i])) continue;
    ++valid;
    const Vector3d p = c.points[i].cast<double>();
    // Noise along the ray moves a point off the surface by at most |noise| (6 sigma here).
    EXPECT_NEAR(p.norm(), 1.0, 0.012 + 1.3e-3) << "pixel " << i;
    EXPECT_GT(c.normals[i].cast<double>().dot(p.normalized()), std::cos(5 * M_PI / 180));
  }
  // The sphere's apparent disc: a circle of angular radius asin(1 / distance).
  const double distance = o.sensor_to_world.translation().norm();
  const double f = 0.5 * o.width / std::tan(0.5 * o.horizontal_fov_deg * M_PI / 180.0);
  const double radius_px = f * std::tan(std::asin(1 / distance));
  const double disc = M_PI * radius_px * radius_px;
  EXPECT_NEAR(static_cast<double>(valid), disc, 0.03 * disc);
}

TEST(MeshScanner, SameScanWhateverTheThreads) {
  const TriangleMesh sphere = test::icosphere(3, 1.0f);
  RangeScanOptions o = small_scan({0.5, -3.0, 1.0});
  o.noise_sigma = 0.01;
  set_thread_limit(1);
  const PointCloud a = scan_mesh(sphere, o);
  set_thread_limit(0);
  const PointCloud b = scan_mesh(sphere, o);
  EXPECT_TRUE(a.identical_to(b));
  o.seed = 2;
  EXPECT_FALSE(scan_mesh(sphere, o).identical_to(a));
  // Building the tree once gives the same scan.
  EXPECT_TRUE(scan_mesh(sphere, TriangleBvh(sphere), o).identical_to(scan_mesh(sphere, o)));
}

TEST(MeshScanner, BunnyScansLieOnTheMeshWithinTheNoise) {
  CLOUDFORGE_REQUIRE_DATA(path, "meshes/stanford-bunny.obj");
  const TriangleMesh bunny = read_obj(path);
  Eigen::AlignedBox3d box;
  for (const auto& v : bunny.vertices) box.extend(v.cast<double>());
  const TriangleBvh bvh(bunny);
  RangeScanOptions o;
  o.noise_sigma = 0.0005;
  for (const Eigen::Isometry3d& pose : orbit_viewpoints(box, 3, 2.0, 20, 0, Vector3d::UnitY())) {
    o.sensor_to_world = pose;
    const PointCloud c = scan_mesh(bunny, bvh, o);
    std::size_t valid = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!is_finite(c.points[i])) continue;
      ++valid;
      const double d2 = bvh.closest_point(c.points[i].cast<double>()).squared_distance;
      ASSERT_LT(std::sqrt(d2), 6 * o.noise_sigma) << "pixel " << i;
      ASSERT_NEAR(c.normals[i].norm(), 1.0f, 1e-5f);
    }
    EXPECT_GT(valid, c.size() / 10);
  }
}

TEST(MeshScanner, OrbitViewpointsCircleTheBoxLookingAtItsCentre) {
  const Eigen::AlignedBox3d box(Vector3d(0, 0, 0), Vector3d(2, 2, 2));
  const Vector3d centre(1, 1, 1);
  for (const Vector3d& up : {Vector3d(0, 0, 1), Vector3d(0, 1, 0)}) {
    const auto poses = orbit_viewpoints(box, 4, 2.0, 30, 45, up);
    ASSERT_EQ(poses.size(), 4u);
    for (std::size_t i = 0; i < poses.size(); ++i) {
      const Vector3d offset = poses[i].translation() - centre;
      EXPECT_NEAR(offset.norm(), 2 * std::sqrt(3.0), 1e-12);
      EXPECT_NEAR(std::asin(offset.normalized().dot(up)), M_PI / 6, 1e-12);         // elevation
      EXPECT_TRUE(poses[i].linear().col(2).isApprox(-offset.normalized(), 1e-12));  // looks in
      EXPECT_NEAR(poses[i].linear().determinant(), 1.0, 1e-12);
      EXPECT_LT(poses[i].linear().col(1).dot(up), 0);  // image y is down
      // Consecutive sensors are 90 degrees apart around `up`.
      const Vector3d flat = offset - up * up.dot(offset);
      const Vector3d next = poses[(i + 1) % 4].translation() - centre;
      EXPECT_NEAR(flat.normalized().dot((next - up * up.dot(next)).normalized()), 0, 1e-12);
      EXPECT_GT(up.dot(flat.cross(next)), 0);  // counter-clockwise seen from up
    }
    // Azimuth 45 from +x: the first sensor is on the +x side.
    EXPECT_GT(poses[0].translation().x(), centre.x());
  }
  EXPECT_TRUE(orbit_viewpoints(box, 0, 2, 0, 0).empty());
  EXPECT_THROW(orbit_viewpoints(Eigen::AlignedBox3d(), 2, 2, 0, 0), InvalidArgument);
  EXPECT_THROW(orbit_viewpoints(box, 2, 0, 0, 0), InvalidArgument);
  EXPECT_THROW(orbit_viewpoints(box, 2, 2, 90, 0), InvalidArgument);
  RangeScanOptions o;
  o.max_range = 0;
  EXPECT_THROW(scan_mesh(test::icosphere(0, 1), o), InvalidArgument);
  o.max_range = 10;
  o.width = 0;
  EXPECT_THROW(scan_mesh(test::icosphere(0, 1), o), InvalidArgument);
}
