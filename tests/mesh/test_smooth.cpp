// Taubin smoothing of a noisy sphere removes the noise without shrinking it; plain Laplacian
// smoothing shrinks; pinned borders stay; the result does not depend on the thread count.
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/mesh/smooth.hpp"
#include "support/meshes.hpp"

using namespace cloudforge;

namespace {

// The unit sphere (5120 faces) with every vertex moved radially by N(0, 0.01).
TriangleMesh noisy_sphere() {
  TriangleMesh m = test::icosphere(4, 1.0f);
  std::mt19937 rng(11);
  std::normal_distribution<float> noise(0.0f, 0.01f);
  for (auto& v : m.vertices) v *= 1 + noise(rng);
  return m;
}

double mean_radius(const TriangleMesh& m) {
  double sum = 0;
  for (const auto& v : m.vertices) sum += v.norm();
  return sum / double(m.vertices.size());
}

// RMS of |v| - 1: the distance to the true sphere.
double radius_error(const TriangleMesh& m) {
  double sum = 0;
  for (const auto& v : m.vertices) sum += std::pow(double(v.norm()) - 1, 2);
  return std::sqrt(sum / double(m.vertices.size()));
}

}  // namespace

TEST(SmoothTaubin, RemovesNoiseWithoutShrinking) {
  const TriangleMesh noisy = noisy_sphere();
  const TriangleMesh smooth = smooth_taubin(noisy, {.iterations = 10});
  EXPECT_GT(radius_error(noisy), 0.009);
  EXPECT_LT(radius_error(smooth), 0.5 * radius_error(noisy));
  EXPECT_NEAR(mean_radius(smooth), 1.0, 0.01);
  EXPECT_EQ(smooth.triangles, noisy.triangles);
  const TriangleMesh shrunk = smooth_laplacian(noisy, 0.5, 30);
  EXPECT_LT(mean_radius(shrunk), 0.98);
}

TEST(SmoothTaubin, PinnedBorderStaysAndNormalsFollow) {
  TriangleMesh grid = test::square_grid_mesh(1.0f, 10);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> bump(-0.05f, 0.05f);
  for (auto& v : grid.vertices) v.z() = bump(rng);
  grid.vertex_normals.assign(grid.vertices.size(), Eigen::Vector3f::UnitX());
  const TriangleMesh s = smooth_taubin(grid, {.iterations = 5, .pin_boundary = true});
  double before = 0, after = 0;
  for (std::size_t v = 0; v < grid.vertices.size(); ++v) {
    const Eigen::Vector3f p = grid.vertices[v];
    if (std::abs(p.x()) == 1 || std::abs(p.y()) == 1) {
      EXPECT_EQ(s.vertices[v], p);
    } else {
      before += std::abs(p.z());
      after += std::abs(s.vertices[v].z());
    }
    EXPECT_GT(std::abs(s.vertex_normals[v].z()), 0.5f);  // recomputed, no longer +x
  }
  EXPECT_LT(after, 0.5 * before);
}

TEST(SmoothTaubin, SameBitsWhateverTheThreadCount) {
  const TriangleMesh noisy = noisy_sphere();
  set_thread_limit(1);
  const TriangleMesh one = smooth_taubin(noisy);
  set_thread_limit(0);
  EXPECT_TRUE(one.identical_to(smooth_taubin(noisy)));
}

TEST(SmoothTaubin, BadInputIsOneInvalidArgument) {
  TriangleMesh m = test::icosphere(1, 1.0f);
  EXPECT_THROW(smooth_taubin(m, {.lambda = 0}), InvalidArgument);
  EXPECT_THROW(smooth_taubin(m, {.mu = 0.5}), InvalidArgument);
  m.vertices[0].y() = std::numeric_limits<float>::infinity();
  EXPECT_THROW(smooth_taubin(m), InvalidArgument);
}
