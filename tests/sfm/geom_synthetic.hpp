#pragma once
// Synthetic scenes with exact answers for the sfm/ geometry tests: random points seen by known
// cameras (a ring looking at the centre), seeded noise and outliers, and pose comparisons.
#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include "cloudforge/core/split_mix.hpp"
#include "cloudforge/sfm/camera_models.hpp"
#include "cloudforge/sfm/reconstruction.hpp"

namespace cloudforge::test {

// Seeded uniform and normal numbers (Box-Muller on SplitMix64: the same on every platform).
class SceneRandom {
 public:
  explicit SceneRandom(std::uint64_t seed) : rng_(seed) {}
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(rng_.next() >> 11) * 0x1.0p-53;
  }
  double normal(double sigma) {
    const double u1 = uniform(1e-300, 1), u2 = uniform(0, 1);
    return sigma * std::sqrt(-2 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  std::size_t below(std::size_t n) { return rng_.below(n); }

 private:
  SplitMix64 rng_;
};

// World-to-camera pose of a camera at `centre` looking at `target` (+z forward, y down, world z
// up).
inline SfmPose look_at(const Eigen::Vector3d& centre, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - centre).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r.row(0) = x;
  r.row(1) = y;
  r.row(2) = z;
  SfmPose pose;
  pose.rotation = Eigen::Quaterniond(r);
  pose.translation = -(r * centre);
  return pose;
}

struct RingScene {
  SfmCamera camera;
  std::vector<SfmPose> poses;
  std::vector<Eigen::Vector3d> points;
};

// `cameras` cameras on a circle of `radius` at height `height`, looking at the origin, and
// `count` points uniform in the box [-half, half]^3.
inline RingScene ring_scene(std::size_t cameras, std::size_t count, std::uint64_t seed,
                            double radius = 8, double half = 2, double height = 1) {
  RingScene s;
  s.camera = make_camera(CameraModel::SimpleRadial, 1200, 1600, 1200);
  s.camera.params[3] = -0.03;
  for (std::size_t i = 0; i < cameras; ++i) {
    const double a = 6.283185307179586 * static_cast<double>(i) / static_cast<double>(cameras);
    s.poses.push_back(look_at({radius * std::cos(a), radius * std::sin(a), height},
                              Eigen::Vector3d(0.1 * std::sin(3.0 * a), 0, 0)));
  }
  SceneRandom rng(seed);
  for (std::size_t i = 0; i < count; ++i) {
    s.points.emplace_back(rng.uniform(-half, half), rng.uniform(-half, half),
                          rng.uniform(-half, half));
  }
  return s;
}

inline bool in_image(const SfmCamera& c, const Eigen::Vector2d& px) {
  return px.x() >= 0 && px.y() >= 0 && px.x() < c.width && px.y() < c.height;
}

// Angle of the rotation between two orientations, degrees.
inline double rotation_error_deg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b) * 180.0 / 3.14159265358979323846;
}

// Angle between two directions, degrees.
inline double direction_error_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / 3.14159265358979323846;
}

// Largest distance between truth and the similarity-aligned estimates (Umeyama, doubles).
inline double aligned_max_error(const std::vector<Eigen::Vector3d>& estimate,
                                const std::vector<Eigen::Vector3d>& truth) {
  Eigen::Matrix3Xd src(3, estimate.size()), dst(3, truth.size());
  for (std::size_t i = 0; i < estimate.size(); ++i) {
    src.col(static_cast<Eigen::Index>(i)) = estimate[i];
    dst.col(static_cast<Eigen::Index>(i)) = truth[i];
  }
  const Eigen::Matrix4d t = Eigen::umeyama(src, dst, true);
  double worst = 0;
  for (std::size_t i = 0; i < estimate.size(); ++i) {
    const Eigen::Vector3d e = t.topLeftCorner<3, 3>() * estimate[i] + t.topRightCorner<3, 1>();
    worst = std::max(worst, (e - truth[i]).norm());
  }
  return worst;
}

}  // namespace cloudforge::test
