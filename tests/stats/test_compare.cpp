// compare_shapes against known answers: a cloud at a known offset from a cube, a cloud shifted
// against itself, partial coverage (precision 1, recall about one half), normal agreement, noise
// of a known sigma on the bunny, the same bits whatever the thread count, and bad input.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/stats/compare.hpp"
#include "cloudforge/synth/mesh_sampling.hpp"
#include "support/meshes.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

// Samples of the mesh moved `offset` along their normals.
PointCloud offset_samples(const TriangleMesh& mesh, std::size_t n, float offset) {
  PointCloud c = sample_mesh_surface(mesh, n, 7);
  for (std::size_t i = 0; i < c.size(); ++i) c.points[i] += offset * c.normals[i];
  return c;
}

TEST(CompareShapes, ACloudAtAKnownOffsetFromACube) {
  const TriangleMesh cube = test::box_mesh({0, 0, 0}, {1, 1, 1});
  const PointCloud near = offset_samples(cube, 20000, 0.01f);
  const Comparison c =
      compare_shapes({.cloud = &near}, {.mesh = &cube}, {.mesh_samples = 20000, .threshold = 0.02});
  EXPECT_NEAR(c.a_to_b.summary.mean, 0.01, 1e-6);
  EXPECT_NEAR(c.a_to_b.summary.max, 0.01, 1e-6);
  EXPECT_FALSE(c.a_to_b.sampled);
  EXPECT_TRUE(c.b_to_a.sampled);
  EXPECT_EQ(c.b_to_a.summary.count, 20000u);
  EXPECT_GE(c.b_to_a.summary.mean, 0.01 - 1e-6);  // a cube sample is no nearer than the offset
  EXPECT_LT(c.b_to_a.summary.mean, 0.02);
  EXPECT_NEAR(c.chamfer, (c.a_to_b.summary.mean + c.b_to_a.summary.mean) / 2, 1e-12);
  EXPECT_DOUBLE_EQ(c.precision, 1.0);
  EXPECT_NEAR(c.a_to_b.normal_consistency, 1.0, 1e-6);  // offset along the faces' own normals
  // Cube samples by an edge can be nearest to a point offset from the other face.
  EXPECT_GT(c.b_to_a.normal_consistency, 0.99);
  EXPECT_LT(c.b_to_a.normal_consistency, 1.0);
  // Below the offset nothing of A is on B.
  const Comparison tight = compare_shapes({.cloud = &near}, {.mesh = &cube},
                                          {.mesh_samples = 20000, .threshold = 0.005});
  EXPECT_EQ(tight.precision, 0.0);
  EXPECT_EQ(tight.fscore, 0.0);
}

TEST(CompareShapes, AMeshAgainstItselfIsZeroApartAndComplete) {
  const TriangleMesh sphere = test::icosphere(3, 1.0f);
  const Comparison c = compare_shapes({.mesh = &sphere}, {.mesh = &sphere});
  EXPECT_LT(c.hausdorff, 1e-6);
  EXPECT_DOUBLE_EQ(c.fscore, 1.0);
  EXPECT_NEAR(c.normal_consistency, 1.0, 1e-6);
  Eigen::AlignedBox3d box;
  for (const auto& v : sphere.vertices) box.extend(v.cast<double>());
  EXPECT_NEAR(c.threshold, 0.005 * box.diagonal().norm(), 1e-9);  // 0.5% of the box diagonal
}

TEST(CompareShapes, AShiftedGridIsThatFarFromItself) {
  PointCloud a;
  for (int i = 0; i < 20; ++i) {
    for (int k = 0; k < 20; ++k)
      a.points.emplace_back(static_cast<float>(i), static_cast<float>(k), 0);
  }
  a.set_unorganized();
  PointCloud b = a;
  for (auto& p : b.points) p.x() += 0.1f;
  const Comparison c = compare_shapes({.cloud = &a}, {.cloud = &b}, {.threshold = 0.05});
  EXPECT_NEAR(c.a_to_b.summary.mean, 0.1, 1e-6);  // every point's nearest is its own shifted copy
  EXPECT_NEAR(c.b_to_a.summary.mean, 0.1, 1e-6);
  EXPECT_NEAR(c.hausdorff, 0.1, 1e-6);
  EXPECT_EQ(c.precision, 0.0);
  EXPECT_TRUE(std::isnan(c.normal_consistency));  // neither has normals
  const Comparison loose = compare_shapes({.cloud = &a}, {.cloud = &b}, {.threshold = 0.2});
  EXPECT_DOUBLE_EQ(loose.fscore, 1.0);
}

TEST(CompareShapes, HalfOfTheSurfaceIsPreciseButRecallsHalf) {
  const TriangleMesh sphere = test::icosphere(4, 1.0f);
  PointCloud half;
  const PointCloud all = sample_mesh_surface(sphere, 40000, 3);
  for (const auto& p : all.points) {
    if (p.z() > 0) half.points.push_back(p);
  }
  half.set_unorganized();
  const Comparison c = compare_shapes({.cloud = &half}, {.mesh = &sphere}, {.mesh_samples = 40000});
  EXPECT_GT(c.precision, 0.999);
  EXPECT_NEAR(c.recall, 0.5, 0.03);
  EXPECT_NEAR(c.fscore, 2 * c.precision * c.recall / (c.precision + c.recall), 1e-12);
  EXPECT_GT(c.b_to_a.summary.max, 0.9);  // the south pole is far from the northern half
  EXPECT_DOUBLE_EQ(c.hausdorff, c.b_to_a.summary.max);
}

TEST(CompareShapes, NormalsAtRightAnglesDoNotAgree) {
  const TriangleMesh square = test::square_grid_mesh(1.0f, 4);  // z = 0
  PointCloud c = sample_mesh_surface(square, 2000, 1);
  for (auto& n : c.normals) n = Eigen::Vector3f::UnitX();
  EXPECT_NEAR(compare_shapes({.cloud = &c}, {.mesh = &square}).a_to_b.normal_consistency, 0, 1e-6);
  for (auto& n : c.normals) n = -Eigen::Vector3f::UnitZ();  // flipped: orientation is not asked
  EXPECT_NEAR(compare_shapes({.cloud = &c}, {.mesh = &square}).a_to_b.normal_consistency, 1, 1e-6);
  c.normals.clear();
  EXPECT_TRUE(
      std::isnan(compare_shapes({.cloud = &c}, {.mesh = &square}).a_to_b.normal_consistency));
}

TEST(CompareShapes, NoiseOfAKnownSigmaOnTheBunny) {
  CLOUDFORGE_REQUIRE_DATA(bunny, "meshes/stanford-bunny.obj");
  const TriangleMesh mesh = read_mesh(bunny);
  PointCloud noisy = sample_mesh_surface(mesh, 50000, 11);
  std::mt19937 rng(2);
  const float sigma = 2e-4f;  // well below the bunny's feature size: the nearest face is its own
  std::normal_distribution<float> noise(0, sigma);
  for (std::size_t i = 0; i < noisy.size(); ++i) noisy.points[i] += noise(rng) * noisy.normals[i];
  const Comparison c = compare_shapes({.cloud = &noisy}, {.mesh = &mesh});
  // Mean |N(0, sigma)| = sigma sqrt(2 / pi).
  EXPECT_NEAR(c.a_to_b.summary.mean, sigma * std::sqrt(2 / M_PI), 0.05 * sigma);
}

TEST(CompareShapes, SameBitsWhateverTheThreadCount) {
  const TriangleMesh sphere = test::icosphere(4, 1.0f);
  const PointCloud cloud = offset_samples(sphere, 30000, 0.003f);
  set_thread_limit(1);
  const Comparison one = compare_shapes({.cloud = &cloud}, {.mesh = &sphere});
  set_thread_limit(0);
  const Comparison all = compare_shapes({.cloud = &cloud}, {.mesh = &sphere});
  EXPECT_EQ(one.a_to_b.distances, all.a_to_b.distances);
  EXPECT_EQ(one.b_to_a.distances, all.b_to_a.distances);
  EXPECT_EQ(one.chamfer, all.chamfer);
  EXPECT_EQ(one.normal_consistency, all.normal_consistency);
}

TEST(CompareShapes, BadInputIsOneClearError) {
  const TriangleMesh cube = test::box_mesh({0, 0, 0}, {1, 1, 1});
  PointCloud empty;
  PointCloud nan;
  nan.points.assign(3, Eigen::Vector3f::Constant(NAN));
  nan.set_unorganized();
  EXPECT_THROW(compare_shapes({.cloud = &empty}, {.mesh = &cube}), InvalidArgument);
  EXPECT_THROW(compare_shapes({.cloud = &nan}, {.mesh = &cube}), InvalidArgument);
  EXPECT_THROW(compare_shapes({}, {.mesh = &cube}), InvalidArgument);
  EXPECT_THROW(compare_shapes({.cloud = &nan, .mesh = &cube}, {.mesh = &cube}), InvalidArgument);
  EXPECT_THROW(compare_shapes({.mesh = &cube}, {.mesh = &cube}, {.mesh_samples = 0}),
               InvalidArgument);
  EXPECT_THROW(compare_shapes({.mesh = &cube}, {.mesh = &cube}, {.threshold = -1}),
               InvalidArgument);
  TriangleMesh no_faces = cube;
  no_faces.triangles.clear();
  EXPECT_THROW(compare_shapes({.mesh = &cube}, {.mesh = &no_faces}), InvalidArgument);
}

// Points 1e20 m out crashed the search (the hostile review): refused by name instead.
TEST(CompareShapes, CoordinatesFarBeyondAnySurveyAreRefused) {
  PointCloud near, far;
  near.points = {{0, 0, 0}, {1, 0, 0}};
  far.points = {{1e20f, 0, 0}, {1e20f, 1, 0}};
  EXPECT_THROW(compare_shapes({.cloud = &far}, {.cloud = &near}), InvalidArgument);
  EXPECT_THROW(compare_shapes({.cloud = &near}, {.cloud = &far}), InvalidArgument);
  far.points = {{3e8f, 0, 0}, {3e8f, 1, 0}};  // beyond the globe, still measured
  EXPECT_NO_THROW(compare_shapes({.cloud = &far}, {.cloud = &near}));
}

}  // namespace
}  // namespace cloudforge
