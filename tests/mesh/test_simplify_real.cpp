// Quadric edge collapse on real meshes ($CLOUDFORGE_DATA/meshes): the Stanford bunny (scanned,
// holes in its base) and fandisk (a CAD part with sharp creases) at 10% of their faces stay
// close to the original both ways: the simplified surface to the original and back.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cloudforge/io/io.hpp"
#include "cloudforge/mesh/simplify_quadric.hpp"
#include "cloudforge/stats/mesh_distance.hpp"
#include "cloudforge/synth/mesh_sampling.hpp"
#include "mesh/mesh_checks.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

namespace {

// The vertices `from`'s faces use plus 20000 samples on it, measured against `to`.
DistanceSummary one_way(const TriangleMesh& from, const TriangleMesh& to) {
  PointCloud points = sample_mesh_surface(from, 20000, 7);
  std::vector<bool> used(from.vertices.size(), false);  // loose vertices are no surface
  for (const Triangle& t : from.triangles) {
    for (std::uint32_t v : t) used[v] = true;
  }
  for (std::size_t v = 0; v < used.size(); ++v) {
    if (used[v]) points.points.push_back(from.vertices[v]);
  }
  points.normals.clear();
  points.extra.clear();
  points.set_unorganized();
  const std::vector<double> d = point_to_mesh_distances(points, to);
  return summarize_distances(d);
}

double diagonal(const TriangleMesh& m) {
  Eigen::AlignedBox3f box;
  for (const auto& v : m.vertices) box.extend(v);
  return box.diagonal().norm();
}

void check_simplified(const std::string& path, double max_fraction, double mean_fraction) {
  const TriangleMesh original = read_mesh(path);
  const QuadricSimplifyResult r = simplify_quadric(original, {.target_ratio = 0.1});
  EXPECT_TRUE(r.target_reached);
  EXPECT_LE(r.mesh.triangles.size(), original.triangles.size() / 10 + 1);
  for (const auto& [edge, uses] : test::edge_uses(r.mesh)) ASSERT_LE(uses, 2);
  const DistanceSummary there = one_way(r.mesh, original);
  const DistanceSummary back = one_way(original, r.mesh);
  const double diag = diagonal(original);
  const double hausdorff = std::max(there.max, back.max) / diag;
  const double mean = (there.mean + back.mean) / 2 / diag;
  ::testing::Test::RecordProperty("hausdorff_per_diagonal", std::to_string(hausdorff));
  ::testing::Test::RecordProperty("mean_per_diagonal", std::to_string(mean));
  std::printf("%s: %zu faces, Hausdorff %.3e, mean %.3e of the diagonal\n", path.c_str(),
              r.mesh.triangles.size(), hausdorff, mean);
  EXPECT_LT(hausdorff, max_fraction) << path;
  EXPECT_LT(mean, mean_fraction) << path;
}

}  // namespace

TEST(SimplifyQuadricReal, BunnyAtTenPercent) {
  CLOUDFORGE_REQUIRE_DATA(path, "meshes/stanford-bunny.obj");
  check_simplified(path, 0.005, 0.0004);  // Open3D 0.16: 0.0126 and 0.00032
}

TEST(SimplifyQuadricReal, FandiskAtTenPercent) {
  CLOUDFORGE_REQUIRE_DATA(path, "meshes/fandisk.obj");
  check_simplified(path, 0.002, 0.0001);  // Open3D 0.16: 0.0585 and 0.00035
}
