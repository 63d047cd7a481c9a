// organized_fast_mesh on synthetic depth images: face counts from the validity mask alone (2 per
// valid quad, 1 per quad with one hole), orientation towards the sensor, no face across a hole,
// shadowed faces only at a sphere's silhouette, the triangulation types, steps and layouts (the
// limits at a depth step: test_organized_mesh_limits.cpp).
#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/surface/organized_mesh.hpp"
#include "surface/organized_scenes.hpp"

namespace cloudforge {
namespace {

using test::depth_image;

constexpr std::uint32_t kW = 640, kH = 480;
constexpr std::size_t kQuads = (kW - 1) * (kH - 1);
const OrganizedMeshOptions kNoLimits{.shadow_angle_deg = 0};

// Faces the validity mask alone allows: 2 per quad of four valid corners, 1 per quad of three.
std::size_t mask_faces(const PointCloud& c, std::size_t step = 1) {
  std::size_t faces = 0;
  for (std::size_t y = 0; y + step < c.height; y += step) {
    for (std::size_t x = 0; x + step < c.width; x += step) {
      const std::size_t i = y * c.width + x, d = i + step * c.width;
      const int valid = is_finite(c.points[i]) + is_finite(c.points[i + step]) +
                        is_finite(c.points[d]) + is_finite(c.points[d + step]);
      faces += valid == 4 ? 2 : valid == 3 ? 1 : 0;
    }
  }
  return faces;
}

Eigen::Vector3f face_normal(const TriangleMesh& m, const Triangle& f) {
  return (m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]);
}

// Every face's normal points towards the sensor at the origin.
void expect_facing_sensor(const TriangleMesh& m) {
  std::size_t away = 0;
  for (const Triangle& f : m.triangles) away += face_normal(m, f).dot(-m.vertices[f[0]]) <= 0;
  EXPECT_EQ(away, 0U);
}

TEST(OrganizedMesh, PlaneGivesTwoFacesPerQuadFacingTheSensor) {
  const PointCloud front = depth_image(kW, kH, [](double, double) { return 1.5; });
  // A plane tilted 30 degrees about the y axis: z = 2 + tan(30 deg) x along each ray.
  const double k = std::tan(30 * M_PI / 180);
  const PointCloud tilted =
      depth_image(kW, kH, [k](double u, double) { return 2 / (1 - k * (u - test::kCx) / 525); });
  for (const PointCloud* cloud : {&front, &tilted}) {
    for (auto type : {OrganizedTriangulation::AdaptiveCut, OrganizedTriangulation::LeftCut,
                      OrganizedTriangulation::RightCut, OrganizedTriangulation::Quads}) {
      const auto r = organized_fast_mesh(*cloud, {.triangulation = type});
      EXPECT_EQ(r.mesh.triangles.size(), 2 * kQuads);
      EXPECT_EQ(r.mesh.vertices.size(), std::size_t{kW} * kH);
      EXPECT_EQ(r.quads, kQuads);
      EXPECT_EQ(r.too_long + r.at_grazing_angle, 0U);
      expect_facing_sensor(r.mesh);
      EXPECT_NO_THROW(r.mesh.validate());
    }
  }
}

TEST(OrganizedMesh, SphereFacesFollowTheMaskAndOnlyGrazingOnesAreShadowed) {
  const Eigen::Vector3d c(0.05, -0.03, 2.0);
  const PointCloud cloud =
      depth_image(kW, kH, [&](double u, double v) { return test::sphere_depth(u, v, c, 0.5); });
  const auto all = organized_fast_mesh(cloud, kNoLimits);
  EXPECT_EQ(all.mesh.triangles.size(), mask_faces(cloud));
  EXPECT_GT(all.mesh.triangles.size(), 100000U);
  expect_facing_sensor(all.mesh);

  const auto kept = organized_fast_mesh(cloud, {.shadow_angle_deg = 15, .store_shadowed = true});
  EXPECT_EQ(kept.mesh.triangles.size() + kept.shadowed.size(), all.mesh.triangles.size());
  EXPECT_EQ(kept.at_grazing_angle, kept.shadowed.size());
  ASSERT_GT(kept.shadowed.size(), 0U);
  // Shadowed faces lie at the silhouette: the sphere's normal there is nearly across the ray.
  const auto view_angle_deg = [&](const TriangleMesh& m, const Triangle& f) {
    const Eigen::Vector3d p =
        ((m.vertices[f[0]] + m.vertices[f[1]] + m.vertices[f[2]]) / 3).cast<double>();
    return std::acos((p - c).normalized().dot(-p.normalized())) * 180 / M_PI;
  };
  for (const Triangle& f : kept.shadowed) EXPECT_GT(view_angle_deg(kept.mesh, f), 70);
  // Without the test the silhouette's faces are seen almost edge-on; with it the steepest stay
  // well short of that (about 80 degrees: a face goes only when an edge, not just any direction
  // in it, is near the ray).
  const auto steepest = [&](const TriangleMesh& m) {
    double worst = 0;
    for (const Triangle& f : m.triangles) worst = std::max(worst, view_angle_deg(m, f));
    return worst;
  };
  EXPECT_GT(steepest(all.mesh), 85);
  EXPECT_LT(steepest(kept.mesh), 82);
}

TEST(OrganizedMesh, NoFaceUsesAHolePixel) {
  PointCloud cloud = depth_image(kW, kH, [](double, double) { return 1.0; });
  const std::size_t x0 = 200, x1 = 219, y0 = 100, y1 = 109;  // the hole, inclusive
  for (std::size_t y = y0; y <= y1; ++y) {
    for (std::size_t x = x0; x <= x1; ++x) cloud.points[y * kW + x].setConstant(NAN);
  }
  const std::size_t touched = (x1 - x0 + 2) * (y1 - y0 + 2);
  for (bool pixel_indices : {false, true}) {
    const auto r = organized_fast_mesh(cloud, {.pixel_indices = pixel_indices});
    // Quads clear of the hole give 2, the four diagonal to its corners 1.
    EXPECT_EQ(r.mesh.triangles.size(), 2 * (kQuads - touched) + 4);
    for (const Triangle& f : r.mesh.triangles) {
      for (std::uint32_t v : f) ASSERT_TRUE(is_finite(r.mesh.vertices[v]));
    }
  }
}

TEST(OrganizedMesh, TriangulationTypesCutAsDocumented) {
  // Pixels i r / d dr of one quad; dr is farther, so the diagonal i-dr spans the depth change.
  PointCloud quad = depth_image(2, 2, [](double u, double v) { return u + v == 2 ? 1.1 : 1.0; });
  const auto faces = [&](OrganizedTriangulation t) {
    return organized_fast_mesh(quad,
                               {.triangulation = t, .shadow_angle_deg = 0, .pixel_indices = true})
        .mesh.triangles;
  };
  using T = std::vector<Triangle>;
  EXPECT_EQ(faces(OrganizedTriangulation::RightCut), (T{{0, 3, 1}, {0, 2, 3}}));
  EXPECT_EQ(faces(OrganizedTriangulation::LeftCut), (T{{0, 2, 1}, {1, 2, 3}}));
  EXPECT_EQ(faces(OrganizedTriangulation::AdaptiveCut), (T{{0, 2, 1}, {1, 2, 3}}));
  EXPECT_EQ(faces(OrganizedTriangulation::Quads), (T{{0, 3, 1}, {0, 2, 3}}));
  quad.points[1].z() = 1.2f;  // now r-d spans the larger change
  EXPECT_EQ(faces(OrganizedTriangulation::AdaptiveCut), (T{{0, 3, 1}, {0, 2, 3}}));
  quad.points[3].setConstant(NAN);  // one corner gone: its one face, or nothing for quads
  EXPECT_EQ(faces(OrganizedTriangulation::AdaptiveCut), (T{{0, 2, 1}}));
  EXPECT_EQ(faces(OrganizedTriangulation::RightCut), T{});
  EXPECT_EQ(faces(OrganizedTriangulation::Quads), T{});
}

TEST(OrganizedMesh, PixelStepSkipsRowsAndColumns) {
  const PointCloud cloud = depth_image(kW, kH, [](double, double) { return 1.0; });
  for (std::size_t step : {2, 3, 7}) {
    const auto r = organized_fast_mesh(cloud, {.pixel_step = step});
    EXPECT_EQ(r.mesh.triangles.size(), 2 * ((kW - 1) / step) * ((kH - 1) / step));
    EXPECT_EQ(r.mesh.triangles.size(), mask_faces(cloud, step));
    for (std::uint32_t p : r.vertex_pixels) {
      EXPECT_EQ(p % kW % step, 0U);
      EXPECT_EQ(p / kW % step, 0U);
    }
  }
}

TEST(OrganizedMesh, CompactAndPixelLayoutsAgreeAndCarryAttributes) {
  PointCloud cloud = test::box_in_front_of_wall();
  cloud.colors.resize(cloud.size());
  cloud.normals.resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    cloud.colors[i] = {static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(i >> 8), 7};
    cloud.normals[i] = {0, 0, -1};
  }
  cloud.extra.add("label", ScalarType::UInt32, 1, cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) cloud.extra.find("label")->set(i, 0, double(i));
  for (std::size_t i = 0; i < 1000; ++i) cloud.points[kW * 5 + i].setConstant(NAN);

  const auto compact = organized_fast_mesh(cloud, {});
  const auto pixels = organized_fast_mesh(cloud, {.pixel_indices = true});
  ASSERT_EQ(pixels.mesh.vertices.size(), cloud.size());
  ASSERT_EQ(compact.mesh.triangles.size(), pixels.mesh.triangles.size());
  for (std::size_t f = 0; f < compact.mesh.triangles.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(compact.vertex_pixels[compact.mesh.triangles[f][k]], pixels.mesh.triangles[f][k]);
    }
  }
  // Compact: exactly the used pixels, ascending, with their colours, normals and fields.
  std::set<std::uint32_t> used;
  for (const Triangle& f : pixels.mesh.triangles) used.insert(f.begin(), f.end());
  EXPECT_EQ(std::vector<std::uint32_t>(used.begin(), used.end()), compact.vertex_pixels);
  const Attribute* label = compact.mesh.vertex_extra.find("label");
  ASSERT_NE(label, nullptr);
  for (std::size_t v = 0; v < compact.mesh.vertices.size(); ++v) {
    const std::uint32_t p = compact.vertex_pixels[v];
    ASSERT_EQ(compact.mesh.vertex_colors[v], cloud.colors[p]);
    ASSERT_EQ(compact.mesh.vertex_normals[v], cloud.normals[p]);
    ASSERT_EQ(label->get(v), double(p));
  }
  EXPECT_NO_THROW(compact.mesh.validate());
}

TEST(OrganizedMesh, SameFacesWhateverTheThreadCount) {
  const Eigen::Vector3d c(0, 0, 1.5);
  const PointCloud cloud =
      depth_image(kW, kH, [&](double u, double v) { return test::sphere_depth(u, v, c, 0.6); });
  set_thread_limit(1);
  const auto one = organized_fast_mesh(cloud, {.store_shadowed = true});
  set_thread_limit(0);
  const auto many = organized_fast_mesh(cloud, {.store_shadowed = true});
  EXPECT_TRUE(one.mesh.identical_to(many.mesh));
  EXPECT_EQ(one.shadowed, many.shadowed);
}

TEST(OrganizedMesh, RefusesUnorganizedCloudsAndBadOptions) {
  PointCloud flat = depth_image(8, 8, [](double, double) { return 1.0; });
  flat.set_unorganized();
  try {
    organized_fast_mesh(flat);
    FAIL() << "no throw";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.option(), "cloud");
    EXPECT_NE(std::string(e.what()).find("organized PCD"), std::string::npos) << e.what();
  }
  const PointCloud grid = depth_image(8, 8, [](double, double) { return 1.0; });
  PointCloud short_cloud = grid;
  short_cloud.points.pop_back();
  EXPECT_THROW(organized_fast_mesh(short_cloud), InvalidArgument);
  const auto option = [&](const OrganizedMeshOptions& o) {
    try {
      organized_fast_mesh(grid, o);
    } catch (const InvalidArgument& e) {
      return e.option();
    }
    return std::string("no throw");
  };
  EXPECT_EQ(option({.pixel_step = 0}), "pixel_step");
  EXPECT_EQ(option({.max_edge_length = -1}), "max_edge_length");
  EXPECT_EQ(option({.max_edge_length_per_depth = NAN}), "max_edge_length_per_depth");
  EXPECT_EQ(option({.max_edge_length_per_depth2 = INFINITY}), "max_edge_length_per_depth2");
  EXPECT_EQ(option({.shadow_angle_deg = 90}), "shadow_angle_deg");
  EXPECT_EQ(option({.shadow_angle_deg = -1}), "shadow_angle_deg");
  EXPECT_EQ(option({.triangulation = OrganizedTriangulation(9)}), "triangulation");
  // A grid of one column has no quads: an empty mesh, not an error.
  const PointCloud column = depth_image(1, 8, [](double, double) { return 1.0; });
  EXPECT_TRUE(organized_fast_mesh(column).mesh.triangles.empty());
}

}  // namespace
}  // namespace cloudforge