#pragma once
// A sparse photogrammetric model as COLMAP keeps it: cameras (intrinsics, one model per
// physical camera), images (a pose and 2D keypoints), and 3D points with their tracks (which
// keypoint of which image sees them). Dense MVS, meshing and colour mapping read this model.
//
// Conventions (COLMAP's, so its text model round-trips): an image's pose maps world to camera,
// x_cam = R * X + t with R = rotation (unit quaternion), t = translation; the camera looks down
// +z, x right, y down; pixel centres at integer + 0.5 (COLMAP's), i.e. the top-left pixel's
// centre is (0.5, 0.5).
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cloudforge/core/named_values.hpp"
#include "cloudforge/core/point_cloud.hpp"

namespace cloudforge {

// COLMAP's camera models and their parameter order (params):
//   SimplePinhole: f, cx, cy                       Pinhole: fx, fy, cx, cy
//   SimpleRadial:  f, cx, cy, k                    Radial:  f, cx, cy, k1, k2
//   OpenCV:        fx, fy, cx, cy, k1, k2, p1, p2
enum class CameraModel : std::uint8_t { SimplePinhole, Pinhole, SimpleRadial, Radial, OpenCV };
inline constexpr NamedValue<CameraModel> kCameraModelNames[] = {
    {CameraModel::SimplePinhole, "SIMPLE_PINHOLE"},
    {CameraModel::Pinhole, "PINHOLE"},
    {CameraModel::SimpleRadial, "SIMPLE_RADIAL"},
    {CameraModel::Radial, "RADIAL"},
    {CameraModel::OpenCV, "OPENCV"}};

inline constexpr std::uint32_t kInvalidId = std::numeric_limits<std::uint32_t>::max();

struct SfmCamera {
  CameraModel model = CameraModel::SimpleRadial;
  std::uint32_t width = 0, height = 0;  // pixels
  std::vector<double> params;           // in the model's order above
};

struct SfmPose {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // world to camera
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();         // world to camera

  Eigen::Vector3d to_camera(const Eigen::Vector3d& world) const {
    return rotation * world + translation;
  }
  // The camera centre in world coordinates: -R^T t.
  Eigen::Vector3d centre() const { return -(rotation.conjugate() * translation); }
};

struct SfmImage {
  std::string name;                     // file name relative to the image folder
  std::uint32_t camera = 0;             // index into SfmReconstruction::cameras
  bool registered = false;              // false: no pose (not (yet) in the model)
  SfmPose pose;                         // valid when registered
  std::vector<Eigen::Vector2d> points;  // keypoint positions in pixels (COLMAP's convention)
  // Per keypoint: the index of the 3D point it observes in SfmReconstruction::points, or
  // kInvalidId; empty or points.size().
  std::vector<std::uint32_t> point3d;
};

struct SfmObservation {
  std::uint32_t image = 0;     // index into SfmReconstruction::images
  std::uint32_t keypoint = 0;  // index into that image's points
};

// A putative or verified correspondence between keypoint a of one image and keypoint b of another.
struct KeypointMatch {
  std::uint32_t a = 0, b = 0;
  bool operator==(const KeypointMatch&) const = default;
};

struct SfmPoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world
  Rgb8 color{};
  double error = 0;                   // pixels, mean reprojection error over the track
  std::vector<SfmObservation> track;  // at least 2 for a triangulated point
};

struct SfmReconstruction {
  std::vector<SfmCamera> cameras;
  std::vector<SfmImage> images;
  std::vector<SfmPoint> points;
};

}  // namespace cloudforge
