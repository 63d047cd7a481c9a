// The robust re-fit must take each point near a crease to its own face's normal, and leave exact
// planes alone.
#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/features/normals.hpp"

namespace cloudforge {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

// A right-angled roof ridge along y (two 45° faces meeting at x = 0), 0.5 mm noise.
struct Roof {
  PointCloud cloud;
  std::vector<Eigen::Vector3f> truth;
};

Roof roof(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::normal_distribution<float> noise(0.0f, 0.0005f);
  Roof r;
  const Eigen::Vector3f left = Eigen::Vector3f(-1, 0, 1).normalized();
  const Eigen::Vector3f right = Eigen::Vector3f(1, 0, 1).normalized();
  for (int i = 0; i < 40000; ++i) {
    const float x = u(rng), y = u(rng);
    const Eigen::Vector3f n = x < 0 ? left : right;
    r.cloud.points.emplace_back(x, y, 1.0f - std::abs(x) + noise(rng));
    r.truth.push_back(n);
  }
  r.cloud.set_unorganized();
  return r;
}

// Mean unoriented angular error (degrees) over the points within `band` of the ridge line.
double ridge_error(const Roof& r, const NormalsResult& res, float band) {
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < r.truth.size(); ++i) {
    if (std::abs(r.cloud.points[i].x()) > band) continue;
    const double c = std::min(1.0f, std::abs(res.normals[i].dot(r.truth[i])));
    sum += std::acos(c) * kDeg;
    ++n;
  }
  return sum / double(n);
}

TEST(NormalsRefine, CreaseNeighboursStopPullingTheNormal) {
  const Roof r = roof(3);
  const NormalOptions plain{.neighborhood = Neighborhood::knn(30),
                            .orient = NormalOrientation::None};
  NormalOptions refined = plain;
  refined.refine_iterations = 5;
  const NormalsResult a = estimate_normals(r.cloud, plain);
  const NormalsResult b = estimate_normals(r.cloud, refined);
  // Within 3 cm of the ridge (the neighbourhood radius): measured 16.5° plain, 8.6° refined.
  const double before = ridge_error(r, a, 0.03f), after = ridge_error(r, b, 0.03f);
  EXPECT_GT(before, 12.0);         // PCA across the ridge smears toward the bisector
  EXPECT_LT(after, before * 0.6);  // the re-fit takes most points to their own face
  // Away from the ridge both are accurate and close.
  double far = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < r.truth.size(); ++i) {
    if (std::abs(r.cloud.points[i].x()) < 0.2f) continue;
    far += std::acos(std::min(1.0f, std::abs(b.normals[i].dot(r.truth[i])))) * kDeg;
    ++n;
  }
  EXPECT_LT(far / double(n), 1.0);
}

TEST(NormalsRefine, ExactPlaneUnchangedAndDeterministic) {
  PointCloud plane;
  for (int i = 0; i < 50; ++i) {
    for (int j = 0; j < 50; ++j)
      plane.points.emplace_back(0.01f * float(i), 0.01f * float(j), 2.0f);
  }
  plane.set_unorganized();
  NormalOptions o{.neighborhood = Neighborhood::knn(20), .orient = NormalOrientation::None};
  o.refine_iterations = 3;
  const NormalsResult res = estimate_normals(plane, o);
  for (const auto& n : res.normals) EXPECT_NEAR(std::abs(n.z()), 1.0f, 1e-6f);
  const Roof r = roof(5);
  set_thread_limit(1);
  const NormalsResult one = estimate_normals(r.cloud, o);
  set_thread_limit(0);
  const NormalsResult all = estimate_normals(r.cloud, o);
  EXPECT_EQ(one.normals, all.normals);
}

}  // namespace
}  // namespace cloudforge
