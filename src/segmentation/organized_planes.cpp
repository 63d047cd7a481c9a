#include "cloudforge/segmentation/organized_planes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include <Eigen/Eigenvalues>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"

namespace cloudforge {
namespace {

void check_options(const PointCloud& cloud, const OrganizedPlaneOptions& o) {
  if (cloud.points.empty()) throw InvalidArgument("cloud", "is empty");
  if (cloud.height < 2 ||
      static_cast<std::size_t>(cloud.width) * cloud.height != cloud.points.size()) {
    throw InvalidArgument("cloud", "must be organized (height > 1, width * height points)");
  }
  if (o.min_inliers == 0) throw InvalidArgument("min_inliers", "must be > 0");
  if (!(o.angular_threshold_deg > 0 && o.angular_threshold_deg <= 90)) {
    throw InvalidArgument("angular_threshold_deg", "must be in (0, 90] degrees");
  }
  if (!(o.distance_threshold > 0) || !std::isfinite(o.distance_threshold)) {
    throw InvalidArgument("distance_threshold", "must be a finite distance > 0 metres");
  }
  if (!(o.max_curvature > 0 && o.max_curvature <= 1.0 / 3)) {
    throw InvalidArgument("max_curvature", "must be in (0, 1/3]");
  }
}

// `pixels`: ascending.
OrganizedPlane plane_of(const PointCloud& cloud, std::vector<std::size_t> pixels,
                        const Eigen::Vector3d& sensor) {
  OrganizedPlane p;
  for (std::size_t i : pixels) p.centroid += cloud.points[i].cast<double>();
  p.centroid /= static_cast<double>(pixels.size());
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  for (std::size_t i : pixels) {
    const Eigen::Vector3d d = cloud.points[i].cast<double>() - p.centroid;
    c.noalias() += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(c);
  const Eigen::Vector3d values = solver.eigenvalues();
  Eigen::Vector3d n = solver.eigenvectors().col(0);
  if (n.dot(sensor - p.centroid) < 0) n = -n;
  p.coefficients = {n.x(), n.y(), n.z(), -n.dot(p.centroid)};
  const double sum = values.sum();
  p.curvature = sum > 0 ? std::max(0.0, values[0]) / sum : 0;
  p.inliers = std::move(pixels);
  return p;
}

}  // namespace

OrganizedPlanesResult segment_organized_planes(const PointCloud& cloud,
                                               const OrganizedPlaneOptions& options,
                                               const Progress& progress) {
  check_options(cloud, options);
  const std::size_t w = cloud.width, h = cloud.height, n = w * h;
  std::vector<Eigen::Vector3f> normals;
  if (cloud.normals.size() == n) {
    normals = cloud.normals;
  } else {
    normals = estimate_integral_normals(cloud, options.normals, progress.part(0, 0.5)).normals;
  }
  progress.check_cancelled();
  const Eigen::Vector3f sensor = cloud.sensor_pose.translation();
  // Per pixel: the normal toward the sensor, the offset -n.p and the offset limit (scaled by
  // depth^2 when asked); invalid pixels get NaN offsets.
  std::vector<float> offset(n, std::numeric_limits<float>::quiet_NaN());
  std::vector<float> limit(n);
  const auto dist_limit = static_cast<float>(options.distance_threshold);
  const Eigen::Isometry3f to_sensor = cloud.sensor_pose.inverse();
  parallel_for(n, 4096, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const Eigen::Vector3f& p = cloud.points[i];
      Eigen::Vector3f& q = normals[i];
      if (!p.allFinite() || !q.allFinite() || !(q.norm() > 0)) continue;
      q.normalize();
      if (q.dot(sensor - p) < 0) q = -q;
      offset[i] = -q.dot(p);
      const float depth = (to_sensor * p).z();
      limit[i] = options.depth_scaled_distance ? dist_limit * depth * depth : dist_limit;
    }
  });
  const auto cos_limit = static_cast<float>(std::cos(options.angular_threshold_deg * M_PI / 180));
  // PCL's comparator takes the limit of the pair's later pixel in raster order (the right or
  // lower one): max(a, b) keeps the relation symmetric and PCL's.
  const auto joined = [&](std::size_t a, std::size_t b) {
    return std::isfinite(offset[b]) && normals[a].dot(normals[b]) > cos_limit &&
           std::abs(offset[a] - offset[b]) < limit[std::max(a, b)];
  };

  std::vector<std::int32_t> region(n, -1);
  std::vector<std::size_t> region_size;
  std::vector<std::size_t> stack;
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (region[seed] >= 0 || !std::isfinite(offset[seed])) continue;
    if (seed % (16 * w) == 0) progress.check_cancelled();
    const auto id = static_cast<std::int32_t>(region_size.size());
    std::size_t size = 0;
    region[seed] = id;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const std::size_t i = stack.back();
      stack.pop_back();
      ++size;
      const std::size_t u = i % w, v = i / w;
      const std::size_t next[4] = {u > 0 ? i - 1 : n, u + 1 < w ? i + 1 : n, v > 0 ? i - w : n,
                                   v + 1 < h ? i + w : n};
      for (std::size_t j : next) {
        if (j == n || region[j] >= 0 || !joined(i, j)) continue;
        region[j] = id;
        stack.push_back(j);
      }
    }
    region_size.push_back(size);
  }
  progress.update(0.8, "organized planes: regions");

  OrganizedPlanesResult out;
  std::vector<std::int32_t> region_of_plane;
  // The pixels of the regions large enough, gathered in one raster pass: ascending, no sort.
  std::vector<std::vector<std::size_t>> pixels(region_size.size());
  for (std::size_t k = 0; k < region_size.size(); ++k) {
    if (region_size[k] >= options.min_inliers) pixels[k].reserve(region_size[k]);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t k = region[i];
    if (k >= 0 && region_size[static_cast<std::size_t>(k)] >= options.min_inliers) {
      pixels[static_cast<std::size_t>(k)].push_back(i);
    }
  }
  for (std::size_t k = 0; k < region_size.size(); ++k) {
    if (region_size[k] < options.min_inliers) continue;
    OrganizedPlane p = plane_of(cloud, std::move(pixels[k]), sensor.cast<double>());
    if (p.curvature > options.max_curvature) continue;
    out.planes.push_back(std::move(p));
    region_of_plane.push_back(static_cast<std::int32_t>(k));
  }
  // Largest first; ties by the first pixel (regions are numbered in raster order of their seeds).
  std::vector<std::size_t> order(out.planes.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return out.planes[a].inliers.size() > out.planes[b].inliers.size();
  });
  std::vector<OrganizedPlane> sorted;
  out.labels.assign(n, -1);
  for (std::size_t rank = 0; rank < order.size(); ++rank) {
    OrganizedPlane& p = out.planes[order[rank]];
    const std::int32_t id = region_of_plane[order[rank]];
    for (std::size_t i : p.inliers) {
      out.labels[i] = static_cast<std::int32_t>(rank);
      const std::size_t u = i % w, v = i / w;
      const bool inside = u > 0 && u + 1 < w && v > 0 && v + 1 < h && region[i - 1] == id &&
                          region[i + 1] == id && region[i - w] == id && region[i + w] == id;
      if (!inside) p.boundary.push_back(i);
    }
    sorted.push_back(std::move(p));
  }
  out.planes = std::move(sorted);
  progress.update(1.0, "organized planes");
  return out;
}

}  // namespace cloudforge
