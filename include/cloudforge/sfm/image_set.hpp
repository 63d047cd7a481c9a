#pragma once
// The photographs of a structure-from-motion job: a folder scanned for JPEG, PNG and TIFF files
// (by their magic bytes, sorted by name), each given a camera (intrinsics guess), and loaded as
// downscaled grey (for features) or RGB (for point colours) images.
//
// Intrinsics, first that applies: a K.txt (3x3 pinhole matrix, COLMAP's pixel convention: the
// top-left pixel's centre is (0.5, 0.5)) for every image of the first image's size; the EXIF
// FocalLengthIn35mmFilm (f = f35 / 36 mm * longest side); the EXIF FocalLength with the sensor
// width from FocalPlaneXResolution and FocalPlaneResolutionUnit; else f = 1.2 * max(w, h), as
// COLMAP, with a warning. Principal point at the image centre unless K.txt gives it.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/image.hpp"
#include "cloudforge/core/named_values.hpp"
#include "cloudforge/io/image/image_io.hpp"
#include "cloudforge/sfm/reconstruction.hpp"

namespace cloudforge {

// Where an image's focal length came from.
enum class FocalSource : std::uint8_t { KFile, Exif35mm, ExifFocalPlane, Default };
inline constexpr NamedValue<FocalSource> kFocalSourceNames[] = {
    {FocalSource::KFile, "k_file"},
    {FocalSource::Exif35mm, "exif_35mm"},
    {FocalSource::ExifFocalPlane, "exif_focal_plane"},
    {FocalSource::Default, "default"}};

struct ImageSetOptions {
  // A K.txt file: "" = use FOLDER/K.txt when it exists; "none" = ignore any K.txt.
  std::string k_file;
  bool single_camera = false;  // one SfmCamera for all images (they must share one size)
  // Pixels, longest side after downscaling (COLMAP's default 3200); 0 = full size. Cameras and
  // loaded images are at the downscaled size.
  std::uint32_t max_image_size = 3200;
  double default_focal_factor = 1.2;  // f = factor * max(w, h) pixels when nothing else is known
  // The model of cameras without a K.txt (COLMAP's default, k = 0); K.txt cameras are Pinhole.
  CameraModel model = CameraModel::SimpleRadial;
  // Unreadable image files (a JPEG/PNG/TIFF signature but a corrupt header): false = throw an
  // IoError naming the file; true = skip it with a note.
  bool skip_unreadable = false;
  std::uint64_t max_pixels = kDefaultMaxImagePixels;  // pixels: larger images are refused
};

struct ImageSetEntry {
  std::string name;  // file name inside the folder
  std::string path;  // folder / name
  ImageFormat format = ImageFormat::Jpeg;
  std::uint32_t width = 0, height = 0;                // pixels, as stored in the file
  std::uint32_t scaled_width = 0, scaled_height = 0;  // pixels, after max_image_size
  std::uint32_t camera = 0;                           // index into ImageSet::cameras
  FocalSource focal_source = FocalSource::Default;
  std::string make, model;  // EXIF Make / Model ("" when absent)
  double focal_mm = 0;      // EXIF FocalLength in mm (0 when absent)
};

struct ImageSet {
  std::string folder;
  std::vector<SfmCamera> cameras;     // at the scaled image sizes
  std::vector<ImageSetEntry> images;  // sorted by name
  std::vector<std::string> notes;     // skipped files and guesses, one line each
};

// Scans `folder` (not recursive). Non-image files (and K.txt) are skipped with a note; images are
// grouped into one camera per distinct (make, model, focal length, size), or one per K.txt size.
// Throws IoError for a missing folder, a malformed K.txt, an unreadable image (unless
// skip_unreadable) or a folder without images; InvalidArgument for options out of range or
// single_camera over images of different sizes.
ImageSet scan_image_folder(const std::string& folder, const ImageSetOptions& options = {});

// A K.txt: 9 numbers (3 rows of 3), the last row 0 0 1, fx, fy > 0. Throws IoError naming the
// file (and line) otherwise.
Eigen::Matrix3d read_k_file(const std::string& path);

// The scaled size for max_image_size (longest side <= max_size, aspect kept, truncated as COLMAP;
// unchanged when already small enough or max_size == 0).
void scaled_size(std::uint32_t width, std::uint32_t height, std::uint32_t max_size,
                 std::uint32_t& scaled_width, std::uint32_t& scaled_height);

// The camera for an image resized to new_width x new_height: focal lengths scale by the size
// ratio per axis, the principal point likewise (COLMAP's convention: c' = c * s, since pixel
// centres are at +0.5); distortion unchanged.
SfmCamera scale_camera(const SfmCamera& camera, std::uint32_t new_width, std::uint32_t new_height);

enum class SfmImageColor : std::uint8_t { Grey, Rgb };

// Loads image `index` of `set` at its scaled size as 8-bit grey (Rec. 601 luma) or 8-bit RGB,
// resized with area averaging. Throws IoError naming the file.
Image load_sfm_image(const ImageSet& set, std::size_t index,
                     SfmImageColor color = SfmImageColor::Grey);

}  // namespace cloudforge
