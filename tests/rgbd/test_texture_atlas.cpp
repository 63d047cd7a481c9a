// Texture atlases on synthetic scenes with known colours: atlas lookups at surface points give the
// pattern, occluded faces take no colour, seam levelling removes an exposure step, OBJ + MTL +
// PNG and glTF round trips.
#include "cloudforge/rgbd/texture_atlas.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/gltf/gltf.hpp"
#include "cloudforge/io/image/image_io.hpp"
#include "cloudforge/io/obj/obj.hpp"
#include "rgbd/texture_test_scene.hpp"
#include "support/meshes.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;
using cloudforge::test::look_at;
using cloudforge::test::pattern;
using cloudforge::test::pattern_value;
using cloudforge::test::test_intrinsics;

namespace {

// Bilinear lookup at (u, v) with the atlas convention (origin bottom left, v up).
Eigen::Vector3f sample_atlas(const Image& atlas, const Eigen::Vector2f& uv) {
  const double x =
      std::clamp(static_cast<double>(uv.x()) * atlas.width - 0.5, 0.0, atlas.width - 1.0);
  const double y =
      std::clamp((1.0 - static_cast<double>(uv.y())) * atlas.height - 0.5, 0.0, atlas.height - 1.0);
  const auto x0 = static_cast<std::uint32_t>(x), y0 = static_cast<std::uint32_t>(y);
  const std::uint32_t x1 = std::min(x0 + 1, atlas.width - 1),
                      y1 = std::min(y0 + 1, atlas.height - 1);
  const float ax = static_cast<float>(x - x0), ay = static_cast<float>(y - y0);
  auto px = [&](std::uint32_t a, std::uint32_t b) {
    return Eigen::Vector3f(atlas.at<std::uint8_t>(a, b, 0), atlas.at<std::uint8_t>(a, b, 1),
                           atlas.at<std::uint8_t>(a, b, 2));
  };
  return (1 - ay) * ((1 - ax) * px(x0, y0) + ax * px(x1, y0)) +
         ay * ((1 - ax) * px(x0, y1) + ax * px(x1, y1));
}

// The surface point and UV at barycentric weights w of face t.
std::pair<Eigen::Vector3f, Eigen::Vector2f> at_weights(const TriangleMesh& mesh,
                                                       const std::vector<Eigen::Vector2f>& uvs,
                                                       std::size_t t, const Eigen::Vector3f& w) {
  Eigen::Vector3f p = Eigen::Vector3f::Zero();
  Eigen::Vector2f uv = Eigen::Vector2f::Zero();
  for (std::size_t k = 0; k < 3; ++k) {
    p += w[static_cast<Eigen::Index>(k)] * mesh.vertices[mesh.triangles[t][k]];
    uv += w[static_cast<Eigen::Index>(k)] * uvs[3 * t + k];
  }
  return {p, uv};
}

struct Scene {
  TriangleMesh mesh;
  std::vector<Camera> cameras;
  std::vector<Image> images;
};

Scene sphere_scene() {
  Scene s;
  s.mesh = test::icosphere(3, 1.0f);
  for (const Eigen::Vector3d& eye :
       {Eigen::Vector3d(3, 0, 0.5), Eigen::Vector3d(-3, 0.2, 0), Eigen::Vector3d(0, 3, -0.4),
        Eigen::Vector3d(0.3, -3, 0.2), Eigen::Vector3d(0.2, 0.4, 3),
        Eigen::Vector3d(-0.1, 0.2, -3)}) {
    const Eigen::Vector3d up =
        std::fabs(eye.z()) > 2 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
    s.cameras.push_back({test_intrinsics(200, 200, 220), look_at(eye, {0, 0, 0}, up)});
    s.images.push_back(test::render_pattern(s.mesh, s.cameras.back()));
  }
  return s;
}

// Two cameras above the plane z = 0, one left and one right: the left half faces the left one.
Scene two_view_plane(float right_exposure) {
  Scene s;
  s.mesh = test::square_grid_mesh(1.0f, 24);
  for (double x : {-1.2, 1.2}) {
    s.cameras.push_back({test_intrinsics(240, 200, 160),
                         look_at({x, 0, 2.0}, {0, 0, 0}, Eigen::Vector3d::UnitY())});
    s.images.push_back(
        test::render_pattern(s.mesh, s.cameras.back(), x > 0 ? right_exposure : 1.0f));
  }
  return s;
}

// Mean over seam edges of the colour difference between the two sides' atlas lookups at the
// edge's midpoint (each side through its own face's UVs).
double seam_discontinuity(const TriangleMesh& mesh, const TextureAtlasResult& r,
                          std::size_t* seams) {
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    for (std::size_t g = f + 1; g < mesh.triangles.size(); ++g) {
      if (r.face_view[f] == r.face_view[g] || r.face_view[f] < 0 || r.face_view[g] < 0) continue;
      // Shared corners of f and g.
      std::vector<std::pair<std::size_t, std::size_t>> shared;
      for (std::size_t a = 0; a < 3; ++a) {
        for (std::size_t b = 0; b < 3; ++b) {
          if (mesh.triangles[f][a] == mesh.triangles[g][b]) shared.emplace_back(a, b);
        }
      }
      if (shared.size() != 2) continue;
      const Eigen::Vector2f uv_f = 0.5f * (r.triangle_uvs[3 * f + shared[0].first] +
                                           r.triangle_uvs[3 * f + shared[1].first]);
      const Eigen::Vector2f uv_g = 0.5f * (r.triangle_uvs[3 * g + shared[0].second] +
                                           r.triangle_uvs[3 * g + shared[1].second]);
      sum += (sample_atlas(r.atlas, uv_f) - sample_atlas(r.atlas, uv_g)).cwiseAbs().mean();
      ++n;
    }
  }
  *seams = n;
  return n > 0 ? sum / static_cast<double>(n) : 0;
}

}  // namespace

TEST(TextureAtlas, LookupsAtSurfacePointsGiveThePattern) {
  const Scene s = sphere_scene();
  for (bool level : {false, true}) {
    SCOPED_TRACE(level ? "levelled" : "not levelled");
    const TextureAtlasResult r =
        estimate_texture_atlas(s.mesh, s.images, s.cameras, {.level_seams = level});
    EXPECT_EQ(r.unseen_faces, 0u);
    EXPECT_GT(r.chart_count, 5u);
    EXPECT_EQ(r.atlas.width & (r.atlas.width - 1), 0u) << "power of two";
    EXPECT_EQ(r.atlas.height & (r.atlas.height - 1), 0u);
    double sum = 0, worst = 0;
    std::size_t n = 0;
    for (std::size_t t = 0; t < s.mesh.triangles.size(); ++t) {
      for (const Eigen::Vector3f& w :
           {Eigen::Vector3f(Eigen::Vector3f(1, 1, 1) / 3), Eigen::Vector3f(0.7f, 0.2f, 0.1f),
            Eigen::Vector3f(0.05f, 0.05f, 0.9f)}) {
        const auto [p, uv] = at_weights(s.mesh, r.triangle_uvs, t, w);
        const double e = (sample_atlas(r.atlas, uv) - pattern_value(p)).cwiseAbs().maxCoeff();
        sum += e, worst = std::max(worst, e), ++n;
      }
    }
    EXPECT_LT(sum / static_cast<double>(n), 2.5);
    EXPECT_LT(worst, 12.0);
  }
}

TEST(TextureAtlas, OccludedFacesTakeNoColourFromTheOccluder) {
  const test::OccludedPlane scene = test::occluded_plane();
  const TriangleMesh& mesh = scene.mesh;
  const std::size_t plane_faces = scene.plane_faces;
  const TextureAtlasResult r =
      estimate_texture_atlas(mesh, std::span(&scene.image, 1), std::span(&scene.camera, 1));
  std::size_t hidden = 0;
  for (std::size_t t = 0; t < plane_faces; ++t) {
    const auto [p, uv] = at_weights(mesh, r.triangle_uvs, t, Eigen::Vector3f(1, 1, 1) / 3);
    const Eigen::Vector3f c = sample_atlas(r.atlas, uv);
    if (r.face_view[t] < 0) {
      ++hidden;
      EXPECT_LT((c - Eigen::Vector3f(128, 128, 128)).cwiseAbs().maxCoeff(), 1.0f)
          << "unseen colour";
    } else {
      EXPECT_LT((c - pattern_value(p)).cwiseAbs().maxCoeff(), 6.0f) << "face " << t;
    }
    EXPECT_FALSE(c.x() > 200 && c.y() < 60 && c.z() < 60) << "occluder red on face " << t;
  }
  EXPECT_GT(hidden, 100u);
  EXPECT_EQ(r.unseen_faces, hidden);
}

TEST(TextureAtlas, SeamLevellingRemovesAnExposureStep) {
  const Scene s = two_view_plane(0.6f);
  std::size_t seams_off = 0, seams_on = 0;
  const TextureAtlasResult off =
      estimate_texture_atlas(s.mesh, s.images, s.cameras, {.level_seams = false});
  const TextureAtlasResult on = estimate_texture_atlas(s.mesh, s.images, s.cameras);
  // Both views are used, split near x = 0.
  EXPECT_EQ(off.face_view, on.face_view);
  EXPECT_GT(std::count(on.face_view.begin(), on.face_view.end(), 0), 300);
  EXPECT_GT(std::count(on.face_view.begin(), on.face_view.end(), 1), 300);
  const double before = seam_discontinuity(s.mesh, off, &seams_off);
  const double after = seam_discontinuity(s.mesh, on, &seams_on);
  EXPECT_GT(seams_on, 20u);
  EXPECT_GT(before, 25.0) << "a 0.6 exposure step on colours around 128";
  EXPECT_LT(after, 0.15 * before);
  EXPECT_LT(after, 4.0);
  // Equal exposures: the gains stay close to 1.
  const TextureAtlasResult equal =
      estimate_texture_atlas(s.mesh, two_view_plane(1.0f).images, s.cameras);
  for (const auto& g : equal.chart_gain)
    EXPECT_LT((g - Eigen::Vector3f::Ones()).cwiseAbs().maxCoeff(), 0.03f);
}

TEST(TextureAtlas, LabelSmoothingLeavesFewerCharts) {
  const Scene s = sphere_scene();
  const TextureAtlasResult raw =
      estimate_texture_atlas(s.mesh, s.images, s.cameras, {.smoothing_passes = 0});
  const TextureAtlasResult smooth =
      estimate_texture_atlas(s.mesh, s.images, s.cameras, {.smoothing_passes = 5});
  EXPECT_LE(smooth.chart_count, raw.chart_count);
  EXPECT_GE(smooth.chart_count, 6u);
}

TEST(TextureAtlas, ShrinksToMaxSizeAndIsDeterministic) {
  const Scene s = sphere_scene();
  const TextureAtlasResult r =
      estimate_texture_atlas(s.mesh, s.images, s.cameras, {.max_size = 256, .power_of_two = false});
  EXPECT_LE(std::max(r.atlas.width, r.atlas.height), 256u);
  EXPECT_LT(r.texels_per_pixel, 1.0);
  set_thread_limit(1);
  const TextureAtlasResult one = estimate_texture_atlas(s.mesh, s.images, s.cameras);
  set_thread_limit(0);
  const TextureAtlasResult many = estimate_texture_atlas(s.mesh, s.images, s.cameras);
  EXPECT_EQ(one.atlas.data, many.atlas.data);
  EXPECT_EQ(one.triangle_uvs, many.triangle_uvs);
  EXPECT_EQ(one.face_view, many.face_view);
}

TEST(TextureAtlas, ObjMtlPngAndGltfRoundTrip) {
  const Scene s = two_view_plane(0.8f);
  TriangleMesh mesh = s.mesh;
  const TextureAtlasResult r = add_texture_atlas(mesh, s.images, s.cameras);
  test::TempDir dir;
  const std::string obj = dir.file("plane.obj");
  ObjWriteOptions obj_options;
  obj_options.texture = &r.atlas;
  write_obj(obj, mesh, obj_options);
  const TriangleMesh back = read_obj(obj);
  EXPECT_EQ(back.triangle_uvs, mesh.triangle_uvs);
  EXPECT_EQ(back.triangles, mesh.triangles);
  const std::string obj_text = test::read_bytes(obj);
  EXPECT_NE(obj_text.find("mtllib plane.mtl\n"), std::string::npos);
  EXPECT_NE(obj_text.find("usemtl textured\n"), std::string::npos);
  const std::string mtl = test::read_bytes(dir.file("plane.mtl"));
  EXPECT_NE(mtl.find("newmtl textured\n"), std::string::npos);
  EXPECT_NE(mtl.find("map_Kd plane.png\n"), std::string::npos);
  const Image png = read_image(dir.file("plane.png"));
  EXPECT_EQ(png.width, r.atlas.width);
  EXPECT_EQ(png.channels, 3u);
  EXPECT_EQ(png.data, r.atlas.data);

  const std::string glb = dir.file("plane.glb");
  GltfWriteOptions gltf_options;
  gltf_options.texture = GltfTexture{"image/png", encode_png(r.atlas)};
  write_gltf(glb, mesh, gltf_options);
  const GltfMesh g = read_gltf(glb);
  ASSERT_TRUE(g.texture.has_value());
  EXPECT_EQ(parse_image(g.texture->bytes, "texture").data, r.atlas.data);
  ASSERT_EQ(g.mesh.triangle_uvs.size(), mesh.triangle_uvs.size());
  for (std::size_t i = 0; i < mesh.triangle_uvs.size(); ++i) {
    EXPECT_LT((g.mesh.triangle_uvs[i] - mesh.triangle_uvs[i]).cwiseAbs().maxCoeff(), 1e-7f);
  }

  // A textured OBJ of a mesh without UVs fails before anything is written.
  test::TempDir empty;
  try {
    write_obj(empty.file("bad.obj"), s.mesh, obj_options);
    ADD_FAILURE() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.option(), "texture");
  }
  EXPECT_TRUE(std::filesystem::is_empty(empty.path()));
  // A texture the PNG encoder refuses (float) leaves no file either.
  const Image float_texture = Image::make(4, 4, 3, PixelType::Float32);
  obj_options.texture = &float_texture;
  EXPECT_THROW(write_obj(empty.file("bad.obj"), mesh, obj_options), InvalidArgument);
  EXPECT_TRUE(std::filesystem::is_empty(empty.path()));
}

TEST(TextureAtlas, BadOptionsNameTheOption) {
  const Scene s = two_view_plane(1.0f);
  auto option_of = [&](const TextureAtlasOptions& o) {
    try {
      estimate_texture_atlas(s.mesh, s.images, s.cameras, o);
    } catch (const InvalidArgument& e) {
      return e.option();
    }
    return std::string("no error");
  };
  EXPECT_EQ(option_of({.texels_per_pixel = 0}), "texels_per_pixel");
  EXPECT_EQ(option_of({.gutter = 0}), "gutter");
  EXPECT_EQ(option_of({.max_size = 10}), "max_size");
  std::vector<Image> grey = s.images;
  grey[0] = Image::make(240, 200, 1, PixelType::UInt16);
  EXPECT_THROW(estimate_texture_atlas(s.mesh, grey, s.cameras), InvalidArgument);
}
