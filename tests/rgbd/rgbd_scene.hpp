#pragma once
// Analytic RGB-D scenes for the odometry tests and bench: planes and spheres with a smooth
// intensity texture fixed to the world, ray-cast exactly into float depth and 16-bit grey images.
#include <vector>

#include <Eigen/Geometry>

#include "cloudforge/core/camera.hpp"
#include "cloudforge/core/image.hpp"

namespace cloudforge::test {

struct ScenePlane {
  Eigen::Vector3d normal;  // unit
  double offset = 0;       // the plane normal . x = offset
};
struct SceneSphere {
  Eigen::Vector3d centre;
  double radius = 0;
};
struct RgbdScene {
  std::vector<ScenePlane> planes;
  std::vector<SceneSphere> spheres;
  bool textured = true;  // false: intensity 0.5 everywhere
};

// A 2.8 x 2.2 x 4 m room around the origin (front wall at z = 3, floor at y = 1.1 as the camera's
// y points down) with three spheres in front of the camera.
RgbdScene box_room();
// One textured plane z = distance, nothing else.
RgbdScene textured_wall(double distance);

struct RenderedFrame {
  Image depth;   // float32 metres along the camera's z, 0 where the ray hits nothing
  Image colour;  // 16-bit grey: the texture at the hit
};
// Ray-casts `scene` through each pixel centre of a camera at `camera_to_world`.
RenderedFrame render(const RgbdScene& scene, const PinholeIntrinsics& intrinsics,
                     const Eigen::Isometry3d& camera_to_world, double max_range = 10);

// Kinect-like intrinsics: fx = fy = 525 scaled to width x height (cx, cy at the centre).
PinholeIntrinsics kinect_intrinsics(std::uint32_t width = 640, std::uint32_t height = 480);

// Angle of the rotation between two poses in degrees and distance between translations in metres.
double rotation_error_deg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);
double translation_error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

}  // namespace cloudforge::test
