#pragma once
// Registration cases with a known answer for the global searches: two partial, independently
// sampled and noisy views of the Stanford bunny mesh (each the surface facing its own viewpoint,
// the viewpoints 75 degrees apart, about 60% overlap), one moved by a known pose.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/transform.hpp"
#include "cloudforge/core/triangle_mesh.hpp"
#include "cloudforge/registration/icp.hpp"

namespace cloudforge::test {

inline SimilarityTransform rigid(double degrees, const Eigen::Vector3d& axis,
                                 const Eigen::Vector3d& translation) {
  SimilarityTransform s;
  s.rotation = Eigen::AngleAxisd(degrees * M_PI / 180, axis.normalized()).matrix();
  s.translation = translation;
  return s;
}

inline double rotation_error_deg(const SimilarityTransform& a, const SimilarityTransform& b) {
  return Eigen::AngleAxisd(a.rotation.transpose() * b.rotation).angle() * 180 / M_PI;
}

// How far apart the two transforms put the centroid of `cloud` (metres): the translation error
// where the object is, not at the origin (there a rotation error moves it by its lever arm).
inline double displacement_error(const SimilarityTransform& a, const SimilarityTransform& b,
                                 const PointCloud& cloud) {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : cloud.points) centre += p.cast<double>();
  centre /= static_cast<double>(cloud.points.size());
  return (a.apply(centre) - b.apply(centre)).norm();
}

// Area-uniform samples of the part of `mesh` facing `view` (n . view > 0), with Gaussian noise of
// `sigma` metres; the sensor (sensor_pose) one mesh diagonal along `view` from the mesh's centre.
inline PointCloud facing_view(const TriangleMesh& mesh, const Eigen::Vector3f& view, std::size_t n,
                              float sigma, std::uint32_t seed) {
  std::vector<double> cumulative;
  double total = 0;
  Eigen::AlignedBox3f box;
  for (const auto& v : mesh.vertices) box.extend(v);
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3f a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    const Eigen::Vector3f normal = (b - a).cross(c - a);
    total += normal.dot(view) > 0 ? 0.5 * static_cast<double>(normal.norm()) : 0.0;
    cumulative.push_back(total);
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<float> noise(0, sigma);
  PointCloud cloud;
  while (cloud.points.size() < n) {
    const auto f = static_cast<std::size_t>(
        std::lower_bound(cumulative.begin(), cumulative.end(), u(rng) * total) -
        cumulative.begin());
    const auto& t = mesh.triangles[std::min(f, mesh.triangles.size() - 1)];
    const Eigen::Vector3f a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    double s = u(rng), r = u(rng);
    if (s + r > 1) {
      s = 1 - s;
      r = 1 - r;
    }
    const Eigen::Vector3f p = a + static_cast<float>(s) * (b - a) + static_cast<float>(r) * (c - a);
    cloud.points.push_back(p + Eigen::Vector3f(noise(rng), noise(rng), noise(rng)));
  }
  cloud.set_unorganized();
  cloud.sensor_pose.translation() = box.center() + box.diagonal().norm() * view.normalized();
  return cloud;
}

// bun0.pcd -> bun4.pcd (PCL's test scans of the bunny, 397 and 361 points), the reference for the
// global searches: coarse-to-fine point-to-point ICP (estimate_icp at 0.03, 0.01, then 0.004 m)
// started from 72 guesses (rotations of 0..345 degrees in 15 degree steps about x, y and z through
// the centroids, the centroids matched). 35 of them converged to this transform, with fitness
// 0.640 and inlier RMSE 2.53 mm at 4 mm; every other basin had fitness below 0.2. About 34.4
// degrees about -y, as the scans' names (0 and 45 degrees on the turntable) lead one to expect
// roughly.
inline SimilarityTransform bun0_to_bun4() {
  SimilarityTransform t;
  t.rotation = Eigen::Quaterniond(0.9551965, 0.0074224, -0.2958340, -0.0051833)
                   .normalized()
                   .toRotationMatrix();
  t.translation = {0.0366678, -0.0007100, 0.0380848};
  return t;
}

struct PartialOverlapCase {
  PointCloud source, target;
  SimilarityTransform truth;  // source -> target
  double diagonal = 0;        // metres, the mesh's bounding-box diagonal
};

// The two views (75 degrees apart), the source moved by truth^-1 (so truth brings it back).
inline PartialOverlapCase partial_overlap_case(const TriangleMesh& mesh, double degrees,
                                               std::uint32_t seed) {
  PartialOverlapCase c;
  Eigen::AlignedBox3f box;
  for (const auto& v : mesh.vertices) box.extend(v);
  c.diagonal = box.diagonal().norm();
  const float sigma = static_cast<float>(0.001 * c.diagonal);
  const Eigen::Vector3f first(1, 0.2f, 0.3f);
  const Eigen::Vector3f second =
      Eigen::AngleAxisf(75 * static_cast<float>(M_PI) / 180, Eigen::Vector3f::UnitY()) * first;
  c.target = facing_view(mesh, second, 6000, sigma, seed);
  PointCloud view = facing_view(mesh, first, 6000, sigma, seed + 1000);
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  const Eigen::Vector3d axis(g(rng), g(rng), g(rng));
  const Eigen::Vector3d shift = 0.3 * c.diagonal * Eigen::Vector3d(g(rng), g(rng), g(rng));
  c.truth = rigid(degrees, axis, shift);
  transform_in_place(view, c.truth.inverse());
  c.source = std::move(view);
  return c;
}

// A short fine registration from `guess`: point-to-point ICP at 1% of the diagonal, then at 0.5%
// (the wide stage alone is pulled a few tenths of a degree by pairs across the overlap's border).
inline IcpResult refine(const PartialOverlapCase& c, const SimilarityTransform& guess) {
  const IcpResult wide = estimate_icp(
      c.source, c.target,
      {.initial = guess, .max_correspondence_distance = 0.01 * c.diagonal, .max_iterations = 100});
  return estimate_icp(c.source, c.target,
                      {.initial = wide.transform,
                       .max_correspondence_distance = 0.005 * c.diagonal,
                       .max_iterations = 100});
}

}  // namespace cloudforge::test
