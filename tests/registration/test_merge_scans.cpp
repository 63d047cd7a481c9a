// Many scans to one model: 8 simulated scans of the bunny around it, each in a frame of its own
// (unknown poses), merged and fused; the model lies on the true surface and the poses are right.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/registration/merge_scans.hpp"
#include "cloudforge/search/triangle_bvh.hpp"
#include "cloudforge/stats/mesh_distance.hpp"
#include "cloudforge/synth/mesh_scanner.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

TEST(MergeScans, EightBunnyScansWithUnknownPosesMakeOneModelOnTheSurface) {
  CLOUDFORGE_REQUIRE_DATA(path, "meshes/stanford-bunny.obj");
  const TriangleMesh mesh = read_mesh(path);
  const TriangleBvh bvh(mesh);
  Eigen::AlignedBox3d box;
  for (const auto& v : mesh.vertices) box.extend(v.cast<double>());
  const double diagonal = box.diagonal().norm();
  std::vector<PointCloud> scans;
  std::vector<Eigen::Isometry3d> moves;  // world -> each scan's own frame
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  for (std::size_t i = 0; i < 8; ++i) {
    RangeScanOptions o{.width = 240, .height = 180, .noise_sigma = 0.0005, .seed = 10 + i};
    o.sensor_to_world = orbit_viewpoints(
        box, 1, 1.6, i % 2 ? 20 : -5, 45.0 * static_cast<double>(i), Eigen::Vector3d::UnitY())[0];
    PointCloud s = scan_mesh(mesh, bvh, o);
    s.normals.clear();
    Eigen::Isometry3d move = Eigen::Isometry3d::Identity();
    move.linear() = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().matrix();
    move.translation() = Eigen::Vector3d(g(rng), g(rng), g(rng)) * 0.1;
    transform_in_place(s, move);
    scans.push_back(std::move(s));
    moves.push_back(move);
  }
  const MergedScans m = merge_scans(scans);
  EXPECT_TRUE(m.unconnected.empty());
  // Poses relative to scan 0 (the model's frame): pose_i = move_0 * move_i^-1.
  double worst_deg = 0, worst_m = 0;
  for (std::size_t i = 1; i < scans.size(); ++i) {
    const Eigen::Isometry3d truth = moves[0] * moves[i].inverse();
    const Eigen::Isometry3d e = truth.inverse() * m.poses[i];
    worst_deg = std::max(worst_deg, Eigen::AngleAxisd(e.linear()).angle() * 180 / M_PI);
    worst_m = std::max(worst_m, e.translation().norm());
  }
  EXPECT_LT(worst_deg, 0.5);
  EXPECT_LT(worst_m, 0.002 * diagonal);
  // The model, back in the mesh's frame, against the true surface.
  PointCloud model = m.model;
  transform_in_place(model, SimilarityTransform::from_rigid(moves[0].inverse()));
  const DistanceSummary d = summarize_distances(point_to_mesh_distances(model, bvh));
  EXPECT_LT(d.mean, 0.002 * diagonal) << "mean " << d.mean << " m";
  ASSERT_TRUE(m.model.extra.contains("scan"));
  std::printf(
      "merge: worst pose %.3f deg %.2f mm; model %zu points, mean %.3f mm, p95 %.3f mm "
      "from the mesh (diagonal %.1f mm)\n",
      worst_deg, worst_m * 1e3, model.size(), d.mean * 1e3, d.p95 * 1e3, diagonal * 1e3);
}

TEST(MergeScans, FewerThanTwoScansIsAnError) {
  std::vector<PointCloud> one(1);
  EXPECT_THROW(merge_scans(one), InvalidArgument);
}

}  // namespace
}  // namespace cloudforge
