// Big meshes over raw HTTP: above the face budget the info announces a coarse mesh, served at
// coarse/points.bin and coarse/triangles.bin, with far fewer faces on the same surface and the
// layer's colours and normals; a mesh within the budget has none.
#include <cmath>
#include <cstring>
#include <numbers>

#include "cloudforge/io/io.hpp"
#include "cloudforge/viewer/coarse_mesh.hpp"
#include "viewer/server_fixture.hpp"

namespace cloudforge::viewer {
namespace {

using nlohmann::json;

// A unit UV sphere about (2, 0, 0) with outward normals and position colours:
// 2 * rings * segments faces.
TriangleMesh uv_sphere(std::uint32_t rings, std::uint32_t segments) {
  TriangleMesh mesh;
  for (std::uint32_t r = 0; r <= rings; ++r) {
    const double phi = std::numbers::pi * r / rings;
    for (std::uint32_t s = 0; s < segments; ++s) {
      const double theta = 2 * std::numbers::pi * s / segments;
      const Eigen::Vector3f n(static_cast<float>(std::sin(phi) * std::cos(theta)),
                              static_cast<float>(std::sin(phi) * std::sin(theta)),
                              static_cast<float>(std::cos(phi)));
      mesh.vertices.push_back(n + Eigen::Vector3f(2, 0, 0));
      mesh.vertex_normals.push_back(n);
      const auto channel = [](float v) { return static_cast<std::uint8_t>(127.5f + 127 * v); };
      mesh.vertex_colors.push_back({channel(n.x()), channel(n.y()), channel(n.z())});
    }
  }
  for (std::uint32_t r = 0; r < rings; ++r) {
    for (std::uint32_t s = 0; s < segments; ++s) {
      const std::uint32_t a = r * segments + s, b = r * segments + (s + 1) % segments;
      mesh.triangles.push_back({a, a + segments, b});
      mesh.triangles.push_back({b, a + segments, b + segments});
    }
  }
  return mesh;
}

std::uint32_t u32_at(const std::string& blob, std::size_t offset) {
  std::uint32_t v = 0;
  std::memcpy(&v, blob.data() + offset, 4);
  return v;
}

struct CoarseMeshServer : ServerFixture {
  RawResponse get(const std::string& target) { return parse_raw_response(raw_get(port(), target)); }
};

TEST_F(CoarseMeshServer, BigMeshAnnouncesAndServesACoarseMeshOnItsSurface) {
  write_mesh((root / "big.ply").string(), uv_sphere(500, 1000));  // 1M faces
  write_mesh((root / "small.ply").string(), uv_sphere(20, 40));
  layers = std::make_shared<LayerStore>(kDefaultPointBudget, kDefaultFaceBudget);
  layers->add(root / "big.ply");
  layers->add(root / "small.ply");
  start({});
  const RawResponse info = get("/api/layers/0/info");
  ASSERT_EQ(info.status, 200) << info.body;
  const json meta = json::parse(info.body);
  ASSERT_EQ(meta["triangles"], 1000000u);
  ASSERT_TRUE(meta["coarse"].is_object()) << info.body;
  const std::size_t vertices = meta["coarse"]["vertices"], faces = meta["coarse"]["triangles"];
  const double cell = meta["coarse"]["cell_size"];
  EXPECT_LT(faces, 300000u);
  EXPECT_GT(faces, 50000u);

  const RawResponse points = get("/api/layers/0/coarse/points.bin");
  ASSERT_EQ(points.status, 200) << points.body.substr(0, 200);
  const auto* bytes = reinterpret_cast<const std::byte*>(points.body.data());
  const auto positions = decode_positions({bytes, points.body.size()});
  ASSERT_EQ(positions.size(), vertices);
  EXPECT_EQ(u32_at(points.body, 12), 3u) << "colours and normals carried";
  // Normals follow the colours (both 3 bytes a vertex, 4-aligned): outward on a sphere.
  const std::size_t normals_at = 16 + 12 * vertices + ((3 * vertices + 3) & ~std::size_t{3});
  ASSERT_GE(points.body.size(), normals_at + 3 * vertices);
  for (std::size_t i = 0; i < vertices; ++i) {
    const Eigen::Vector3f offset = positions[i] - Eigen::Vector3f(2, 0, 0);
    ASSERT_NEAR(offset.norm(), 1.0, cell) << "vertex " << i << " off the surface";
    const auto* n = reinterpret_cast<const std::int8_t*>(points.body.data() + normals_at + 3 * i);
    const Eigen::Vector3f normal(n[0], n[1], n[2]);
    ASSERT_GT(normal.normalized().dot(offset.normalized()), 0.8f) << "vertex " << i;
  }
  const RawResponse triangles = get("/api/layers/0/coarse/triangles.bin");
  ASSERT_EQ(triangles.status, 200);
  ASSERT_EQ(triangles.body.size(), 12 * faces);
  for (std::size_t i = 0; i < 3 * faces; ++i) {
    ASSERT_LT(u32_at(triangles.body, 4 * i), vertices) << "index " << i;
  }
  // The full mesh is still there for the swap.
  EXPECT_EQ(get("/api/layers/0/triangles.bin").body.size(), 12u * 1000000);

  const json small = json::parse(get("/api/layers/1/info").body);
  EXPECT_TRUE(small["coarse"].is_null());
  EXPECT_EQ(get("/api/layers/1/coarse/points.bin").status, 404);
  EXPECT_EQ(get("/api/layers/1/coarse/triangles.bin").status, 404);
  EXPECT_EQ(get("/api/layers/9/coarse/points.bin").status, 404);
}

TEST_F(CoarseMeshServer, CloudsHaveNoCoarseMeshAndTheBudgetIsInTheConfig) {
  layers = std::make_shared<LayerStore>(100000, 2000);
  layers->add(root / "sub" / "scan.pcd");
  start({});
  EXPECT_TRUE(json::parse(get("/api/layers/0/info").body)["coarse"].is_null());
  EXPECT_EQ(get("/api/layers/0/coarse/points.bin").status, 404);
  EXPECT_EQ(json::parse(get("/api/config").body)["face_budget"], 2000u);
}

TEST(CoarseMesh, AimsAtTheTargetUnderASmallBudgetAndIsBuiltOnce) {
  test::TempDir dir;
  write_mesh((dir.path() / "sphere.ply").string(), uv_sphere(100, 100));  // 20k faces
  LayerStore store(kDefaultPointBudget, 4000);
  store.add(dir.path() / "sphere.ply");
  EXPECT_EQ(coarse_target_faces(4000), 2000u);
  const auto coarse = store.coarse(0);
  ASSERT_TRUE(coarse);
  EXPECT_GT(coarse->triangles, 2000u * 6 / 10);
  EXPECT_LT(coarse->triangles, 2000u * 5 / 4);
  EXPECT_EQ(store.coarse(0), coarse) << "cached, not rebuilt";
  LayerStore roomy(kDefaultPointBudget, 20000);
  roomy.add(dir.path() / "sphere.ply");
  EXPECT_FALSE(roomy.coarse(0)) << "exactly at the budget: sent whole";
}

}  // namespace
}  // namespace cloudforge::viewer
