#pragma once
// How far a sparse model's cameras are from the true ones: the two worlds are related by the
// least-squares similarity of the camera centres (Umeyama, scale included, since a photographic
// model has no scale of its own), then each camera's centre and rotation error is measured in
// the truth's units. The true cameras come from Strecha's `NAME.camera` files (the herzjesu and
// castle benchmarks) or from another sparse model.
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/transform.hpp"
#include "cloudforge/sfm/reconstruction.hpp"
#include "cloudforge/synth/photo_scene.hpp"

namespace cloudforge {

struct TrueCamera {
  std::string name;  // the image's file name (NNNN.jpg for NNNN.jpg.camera)
  SfmPose pose;      // world to camera
  Eigen::Matrix3d intrinsics = Eigen::Matrix3d::Identity();  // K, pixels
  std::uint32_t width = 0, height = 0;
};

// One Strecha camera file: lines 1-3 K, line 4 radial distortion (3 numbers), lines 5-7 the
// rotation R (x_cam = R^T (X - C)), line 8 the centre C, line 9 width and height. Throws IoError
// naming the file and line when a number is missing, not finite, R is not a rotation or the size
// is not positive.
TrueCamera read_strecha_camera(const std::string& path);
// Writes `camera` in that layout (no distortion), numbers in shortest round-trip form; atomic.
void write_strecha_camera(const std::string& path, const TrueCamera& camera);
// The built-in photo scene (synth/photo_scene.hpp) as a photo folder: view_NN.png, K.txt and
// gt_cameras/view_NN.png.camera, each written atomically into `folder` (created when missing);
// returns the true cameras. For tests, `cloudforge sample --photos` and the README example.
std::vector<TrueCamera> write_photo_scene_folder(const std::string& folder,
                                                 const PhotoSceneOptions& options);
// Every `*.camera` file of a folder, sorted by name; IoError when there is none.
std::vector<TrueCamera> read_strecha_cameras(const std::string& folder);
// The registered images of a model as true cameras (to compare one model with another).
std::vector<TrueCamera> cameras_of(const SfmReconstruction& model);

struct CameraError {
  std::string name;
  bool registered = false;  // false: in the truth but not in the model (errors 0)
  double centre_error = 0;  // truth units, after the alignment
  double rotation_error_deg = 0;
};

struct CameraComparison {
  std::vector<CameraError> cameras;  // one per true camera, in the truth's order
  std::size_t registered = 0;        // true cameras the model registered
  SimilarityTransform alignment;     // model world -> true world
  double median_centre_error = 0, max_centre_error = 0;
  double median_rotation_error_deg = 0, max_rotation_error_deg = 0;
  double scene_extent = 0;  // truth units: the largest distance between two true centres
};

// Pairs the model's registered images with the true cameras by image name (the file name part),
// aligns the model on the paired centres and measures every paired camera. InvalidArgument when
// fewer than 3 pairs exist or their centres are collinear.
CameraComparison compare_cameras(const SfmReconstruction& model, std::span<const TrueCamera> truth);

}  // namespace cloudforge
