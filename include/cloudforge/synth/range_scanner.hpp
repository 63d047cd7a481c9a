#pragma once
// A virtual range scanner: ray-casts a built-in analytic scene (floor, wall, box, sphere,
// cylinder) from a pinhole sensor into an organized, noisy, partial scan with a known pose.
// Sample data for the README's main job and ground truth for tests.
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "cloudforge/core/point_cloud.hpp"

namespace cloudforge {

struct RangeScanOptions {
  std::uint32_t width = 320;         // pixels
  std::uint32_t height = 240;        // pixels
  double horizontal_fov_deg = 70.0;  // degrees; square pixels
  double noise_sigma = 0.002;        // metres, Gaussian along each ray
  double max_range = 15.0;           // metres; farther hits are invalid (NaN)
  // Fraction of the hits, in [0, 1], returned at a false range uniform in [0.3, 1) times the true
  // one (dust, rain, mixed pixels): the outliers a real scanner's clouds carry.
  double outlier_fraction = 0.0;
  std::uint64_t seed = 1;  // noise seed; the same seed gives the same scan
  // Sensor to world; the sensor looks along its +z axis, +x right, +y down (as PinholeIntrinsics).
  Eigen::Isometry3d sensor_to_world = Eigen::Isometry3d::Identity();
};

// Sensor pose at `eye` looking at `target`, with `up` (world +z by default) up in the image.
// Looking along `up` itself picks an image x axis perpendicular to the view (world x where it can).
Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                          const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

// `count` sensor poses on a circle of radius 4.5 m around the scene, 1.6 m high.
std::vector<Eigen::Isometry3d> sample_scene_viewpoints(std::size_t count);

// The frame a levelled terrestrial scanner reports in: origin at the sensor, z up (world +z), x
// the horizontal part of the viewing direction (world x when looking straight up or down). Scans
// expressed in it (scanner_frame_scan) have unknown poses up to a heading and a position, as the
// scans a surveyor brings home.
Eigen::Isometry3d level_scanner_frame(const Eigen::Isometry3d& sensor_to_world);

// `scan` (in world coordinates) re-expressed in level_scanner_frame(scan.sensor_pose): points,
// normals and sensor_pose move; nothing else changes. Returns the frame -> world pose used.
Eigen::Isometry3d to_scanner_frame(PointCloud& scan);

// An organized scan in world coordinates: width x height points (NaN where a ray hits nothing),
// colours per object, intensity from the incidence angle, the true surface normal (normals) and
// an "object" extra field (uint8: 0 none, 1 floor, 2 wall, 3 box, 4 sphere, 5 cylinder).
// sensor_pose is the sensor pose. outlier_fraction of the hits are outliers (their normal kept,
// object unchanged). Parallel over rows; deterministic for a seed. O(width*height).
PointCloud scan_sample_scene(const RangeScanOptions& options);

}  // namespace cloudforge
