#pragma once
// What the image set reads from a photograph's header with exiv2 (internal to sfm/).
#include <cstdint>
#include <string>

namespace cloudforge::sfm::detail {

struct ExifInfo {
  std::uint32_t width = 0, height = 0;  // pixels, from the file's header (0 = unknown)
  std::string make, model;              // EXIF Make / Model, trimmed
  double focal_mm = 0;                  // Exif.Photo.FocalLength (0 = absent)
  double focal_35mm = 0;                // Exif.Photo.FocalLengthIn35mmFilm (0 = absent)
  double focal_plane_x_resolution = 0;  // pixels per unit (0 = absent)
  double focal_plane_unit_mm = 0;       // mm per FocalPlaneResolutionUnit (0 = absent/unknown)
  double pixel_x_dimension = 0;         // Exif.Photo.PixelXDimension (0 = absent)
};

// Reads the header of an image file; throws IoError naming the file when exiv2 cannot.
ExifInfo read_exif_info(const std::string& path);

// The focal length in pixels of an image `width` x `height` from its EXIF, 0 when unknown;
// `from_35mm` tells which source gave it.
double exif_focal_pixels(const ExifInfo& info, std::uint32_t width, std::uint32_t height,
                         bool& from_35mm);

}  // namespace cloudforge::sfm::detail
