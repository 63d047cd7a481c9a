// Per-vertex colours and visibility on a synthetic scene whose true colours are known: a sphere
// painted with a procedural pattern, rendered by our rasterizer from known cameras.
#include "cloudforge/rgbd/texture_projection.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "rgbd/texture_test_scene.hpp"
#include "support/meshes.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;
using cloudforge::test::look_at;
using cloudforge::test::pattern;
using cloudforge::test::pattern_value;
using cloudforge::test::test_intrinsics;

namespace {

struct Scene {
  TriangleMesh mesh;
  std::vector<Camera> cameras;
  std::vector<Image> images;
};

Scene sphere_scene() {
  Scene s;
  s.mesh = test::icosphere(4, 1.0f);
  const std::vector<Eigen::Vector3d> eyes = {{3, 0, 0.5},    {-3, 0.2, 0},  {0, 3, -0.4},
                                             {0.3, -3, 0.2}, {0.2, 0.4, 3}, {-0.1, 0.2, -3}};
  for (const auto& eye : eyes) {
    const Eigen::Vector3d up =
        std::fabs(eye.z()) > 2 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
    s.cameras.push_back({test_intrinsics(200, 200, 220), look_at(eye, {0, 0, 0}, up)});
    s.images.push_back(test::render_pattern(s.mesh, s.cameras.back()));
  }
  return s;
}

double colour_error(Rgb8 c, const Eigen::Vector3f& truth) {
  return (Eigen::Vector3f(c.r, c.g, c.b) - truth).cwiseAbs().maxCoeff();
}

}  // namespace

TEST(VertexColors, BestViewMatchesThePatternAndPicksTheBestFacingView) {
  const Scene s = sphere_scene();
  const VertexColorResult r = estimate_vertex_colors(s.mesh, s.images, s.cameras);
  EXPECT_EQ(r.unseen, 0u) << "six views see the whole sphere";
  double worst = 0, sum = 0;
  for (std::size_t i = 0; i < s.mesh.vertices.size(); ++i) {
    const double e = colour_error(r.colors[i], pattern_value(s.mesh.vertices[i]));
    worst = std::max(worst, e), sum += e;
  }
  EXPECT_LT(sum / static_cast<double>(s.mesh.vertices.size()), 1.5);
  EXPECT_LT(worst, 6.0);
  // The chosen view is the visible one with the largest cosine (computed here independently).
  std::vector<std::vector<std::uint8_t>> visible;
  for (const Camera& c : s.cameras) visible.push_back(visible_vertices(s.mesh, c));
  const auto normals = estimate_vertex_normals(s.mesh);
  for (std::size_t i = 0; i < s.mesh.vertices.size(); ++i) {
    int best = -1;
    double best_cos = -2;
    for (std::size_t v = 0; v < s.cameras.size(); ++v) {
      const Eigen::Vector3d dir =
          (s.cameras[v].camera_to_world.translation() - s.mesh.vertices[i].cast<double>())
              .normalized();
      const double c = normals[i].cast<double>().dot(dir);
      if (visible[v][i] && c >= 0.05 && c > best_cos + 1e-6)
        best = static_cast<int>(v), best_cos = c;
    }
    ASSERT_EQ(r.view[i], best) << "vertex " << i;
  }
}

TEST(VertexColors, BlendLiesBetweenTheViewsAndUnseenVerticesAreFlagged) {
  Scene s;
  s.mesh = test::icosphere(3, 1.0f);
  s.cameras = {{test_intrinsics(200, 200, 220), look_at({3, 0, 0}, {0, 0, 0})},
               {test_intrinsics(200, 200, 220), look_at({2.1, 2.1, 0}, {0, 0, 0})}};
  s.images = {test::render_pattern(s.mesh, s.cameras[0], 1.0f),
              test::render_pattern(s.mesh, s.cameras[1], 0.5f)};
  VertexColorOptions options{
      .selection = ViewSelection::Blend, .min_cosine = 0, .unseen_color = Rgb8{1, 2, 3}};
  const VertexColorResult blend = estimate_vertex_colors(s.mesh, s.images, s.cameras, options);
  std::size_t between = 0, unseen = 0;
  const auto v0 = visible_vertices(s.mesh, s.cameras[0]),
             v1 = visible_vertices(s.mesh, s.cameras[1]);
  for (std::size_t i = 0; i < s.mesh.vertices.size(); ++i) {
    const Eigen::Vector3f truth = pattern_value(s.mesh.vertices[i]);
    const Eigen::Vector3f c(blend.colors[i].r, blend.colors[i].g, blend.colors[i].b);
    if (!v0[i] && !v1[i]) {
      ++unseen;
      EXPECT_EQ(blend.view[i], -1);
      EXPECT_EQ(blend.colors[i], (Rgb8{1, 2, 3}));
      continue;
    }
    if (v0[i] && v1[i]) {
      // Between exposure 0.5 and 1 of the truth (a few levels of sampling error allowed).
      EXPECT_TRUE(((c - 0.5f * truth).array() >= -4).all() && ((c - truth).array() <= 4).all())
          << i;
      if (c.sum() > 0.5f * truth.sum() + 15 && c.sum() < truth.sum() - 15) ++between;
    }
  }
  EXPECT_EQ(blend.unseen, unseen);
  EXPECT_GT(unseen, 100u);
  EXPECT_GT(between, 15u) << "vertices seen well by both views mix them";
}

TEST(VertexColors, AnOccluderLeavesNoColourOnWhatItHides) {
  // A patterned plane z = 0 seen from above, a red square hovering between it and the camera.
  const test::OccludedPlane scene = test::occluded_plane();
  const TriangleMesh& mesh = scene.mesh;
  const std::size_t plane_vertices = scene.plane_vertices;
  const Camera& camera = scene.camera;
  const VertexColorResult r =
      estimate_vertex_colors(mesh, std::span(&scene.image, 1), std::span(&camera, 1));
  std::size_t hidden = 0;
  for (std::size_t i = 0; i < plane_vertices; ++i) {
    const Eigen::Vector3f& p = mesh.vertices[i];
    // Hidden: the ray from the camera to p passes through the occluder square.
    const Eigen::Vector3f eye(0, 0, 2.5f);
    const Eigen::Vector3f at = eye + (p - eye) * ((2.5f - 0.8f) / 2.5f);
    const bool occluded = std::fabs(at.x() - 0.1f) < 0.3f && std::fabs(at.y()) < 0.3f;
    if (occluded && std::fabs(at.x() - 0.1f) < 0.28f && std::fabs(at.y()) < 0.28f) {
      ++hidden;
      EXPECT_EQ(r.view[i], -1) << "vertex " << i << " is behind the occluder";
    }
    if (r.view[i] >= 0) {
      EXPECT_LT(colour_error(r.colors[i], pattern_value(p)), 4.0) << "vertex " << i;
    }
  }
  EXPECT_GT(hidden, 30u);
  const auto visible = visible_vertices(mesh, camera);
  for (std::size_t i = plane_vertices; i < mesh.vertices.size(); ++i) EXPECT_TRUE(visible[i]);
}

TEST(VertexColors, SameBitsWhateverTheThreadCount) {
  const Scene s = sphere_scene();
  for (ViewSelection mode : {ViewSelection::Best, ViewSelection::Blend}) {
    set_thread_limit(1);
    const VertexColorResult one =
        estimate_vertex_colors(s.mesh, s.images, s.cameras, {.selection = mode});
    set_thread_limit(0);
    const VertexColorResult many =
        estimate_vertex_colors(s.mesh, s.images, s.cameras, {.selection = mode});
    EXPECT_EQ(one.colors, many.colors);
    EXPECT_EQ(one.view, many.view);
  }
}

TEST(VertexColors, BadInputNamesTheArgument) {
  const Scene s = sphere_scene();
  std::vector<Camera> scaled = s.cameras;
  scaled[2].camera_to_world.linear() *= 1.5;
  EXPECT_EQ(test::invalid_option_of([&] { estimate_vertex_colors(s.mesh, s.images, scaled); }),
            "cameras[2].camera_to_world");
  std::vector<Image> small = s.images;
  small[1] = Image::make(100, 100, 3, PixelType::UInt8);
  EXPECT_EQ(test::invalid_option_of([&] { estimate_vertex_colors(s.mesh, small, s.cameras); }),
            "images[1]");
  EXPECT_EQ(test::invalid_option_of(
                [&] { estimate_vertex_colors(s.mesh, s.images, std::span(s.cameras).first(5)); }),
            "cameras");
  TriangleMesh points = s.mesh;
  points.triangles.clear();
  EXPECT_EQ(test::invalid_option_of([&] { estimate_vertex_colors(points, s.images, s.cameras); }),
            "mesh");
  EXPECT_EQ(test::invalid_option_of(
                [&] { estimate_vertex_colors(s.mesh, s.images, s.cameras, {.min_cosine = 2}); }),
            "min_cosine");
}
