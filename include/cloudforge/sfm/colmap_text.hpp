#pragma once
// COLMAP's text model (cameras.txt, images.txt, points3D.txt) as COLMAP 3.8 writes and reads it,
// and the sparse points as a coloured PLY.
//
// Writing: IDs in the files are the reconstruction's indices + 1; only registered images are
// written (COLMAP's model holds registered images only), every camera is; a keypoint's
// POINT3D_ID is -1 when it observes none. Numbers are written with 17 significant digits, so
// they read back bit-exact. Each file is written atomically (temporary file + rename).
//
// Reading: IDs may be any positive integers in any order (COLMAP's own files); the
// reconstruction's indices follow ascending ID, and the IDs are returned beside it. Every
// reference is checked: an image's camera, a keypoint's 3D point, a track's image and keypoint
// index, and that the tracks and the keypoints' POINT3D_IDs agree. Errors are IoErrors naming the
// file and line.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/sfm/reconstruction.hpp"

namespace cloudforge {

struct ColmapTextModel {
  SfmReconstruction reconstruction;
  std::vector<std::uint32_t> camera_ids;  // the file's CAMERA_ID of each camera index
  std::vector<std::uint32_t> image_ids;   // the file's IMAGE_ID of each image index
  std::vector<std::uint64_t> point_ids;   // the file's POINT3D_ID of each point index
};

// Writes FOLDER/cameras.txt, images.txt and points3D.txt (the folder must exist). Throws
// InvalidArgument for an inconsistent reconstruction (an index out of range, params not matching
// the model), IoError for a failed write.
void write_colmap_text(const std::string& folder, const SfmReconstruction& reconstruction);

// Reads FOLDER/cameras.txt, images.txt and points3D.txt. Throws IoError.
ColmapTextModel read_colmap_text(const std::string& folder);

// The same from the three files' contents; the names are used in messages.
ColmapTextModel parse_colmap_text(std::string_view cameras, std::string_view images,
                                  std::string_view points3d,
                                  const std::string& cameras_name = "cameras.txt",
                                  const std::string& images_name = "images.txt",
                                  const std::string& points3d_name = "points3D.txt");

// The sparse points as a cloud: positions (float) and colours.
PointCloud sparse_point_cloud(const SfmReconstruction& reconstruction);

// Writes the sparse points as a binary PLY with colours (the project's PLY writer, atomic).
void write_sparse_ply(const std::string& path, const SfmReconstruction& reconstruction);

}  // namespace cloudforge
