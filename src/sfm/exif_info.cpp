#include "sfm/exif_info.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"  // exiv2 0.27's std::auto_ptr
#endif
#include <exiv2/exiv2.hpp>

#include "cloudforge/core/error.hpp"

namespace cloudforge::sfm::detail {
namespace {

std::string trimmed(std::string s) {
  const auto not_blank = [](unsigned char c) { return c != ' ' && c != '\0' && c != '\t'; };
  s.erase(s.begin(), std::find_if(s.begin(), s.end(), not_blank));
  s.erase(std::find_if(s.rbegin(), s.rend(), not_blank).base(), s.end());
  return s;
}

const Exiv2::Exifdatum* find(const Exiv2::ExifData& exif, const char* key) {
  const auto it = exif.findKey(Exiv2::ExifKey(key));
  if (it == exif.end() || it->count() == 0) return nullptr;
  return &*it;
}

double number(const Exiv2::ExifData& exif, const char* key) {
  const Exiv2::Exifdatum* d = find(exif, key);
  if (d == nullptr) return 0;
  const double v = static_cast<double>(d->toFloat(0));
  return std::isfinite(v) && v > 0 ? v : 0;
}

}  // namespace

ExifInfo read_exif_info(const std::string& path) {
  static std::once_flag quiet;
  std::call_once(quiet, [] { Exiv2::LogMsg::setLevel(Exiv2::LogMsg::mute); });
  ExifInfo info;
  try {
    Exiv2::Image::AutoPtr image = Exiv2::ImageFactory::open(path);
    if (image.get() == nullptr) throw IoError(path, "not an image exiv2 can read");
    image->readMetadata();
    const int w = image->pixelWidth(), h = image->pixelHeight();
    if (w > 0 && h > 0) {
      info.width = static_cast<std::uint32_t>(w);
      info.height = static_cast<std::uint32_t>(h);
    }
    const Exiv2::ExifData& exif = image->exifData();
    if (const Exiv2::Exifdatum* d = find(exif, "Exif.Image.Make"))
      info.make = trimmed(d->toString());
    if (const Exiv2::Exifdatum* d = find(exif, "Exif.Image.Model")) {
      info.model = trimmed(d->toString());
    }
    info.focal_mm = number(exif, "Exif.Photo.FocalLength");
    info.focal_35mm = number(exif, "Exif.Photo.FocalLengthIn35mmFilm");
    info.focal_plane_x_resolution = number(exif, "Exif.Photo.FocalPlaneXResolution");
    info.pixel_x_dimension = number(exif, "Exif.Photo.PixelXDimension");
    // EXIF: 2 inch, 3 centimetre; TIFF/EP adds 4 millimetre, 5 micrometre. 1 (none) is unusable.
    switch (static_cast<int>(number(exif, "Exif.Photo.FocalPlaneResolutionUnit"))) {
      case 2:
        info.focal_plane_unit_mm = 25.4;
        break;
      case 3:
        info.focal_plane_unit_mm = 10;
        break;
      case 4:
        info.focal_plane_unit_mm = 1;
        break;
      case 5:
        info.focal_plane_unit_mm = 0.001;
        break;
      default:
        info.focal_plane_unit_mm = 0;
    }
  } catch (const Exiv2::AnyError& e) {
    throw IoError(path, std::string("cannot read the image header: ") + e.what());
  }
  return info;
}

double exif_focal_pixels(const ExifInfo& info, std::uint32_t width, std::uint32_t height,
                         bool& from_35mm) {
  from_35mm = false;
  const double longest = static_cast<double>(std::max(width, height));
  if (info.focal_35mm > 0) {
    // 35 mm film is 36 mm wide: the equivalent focal length over 36 mm, in long-side pixels.
    from_35mm = true;
    return info.focal_35mm / 36.0 * longest;
  }
  if (info.focal_mm > 0 && info.focal_plane_x_resolution > 0 && info.focal_plane_unit_mm > 0) {
    // Pixels per mm on the sensor, for the image the camera recorded (PixelXDimension wide).
    double f = info.focal_mm * info.focal_plane_x_resolution / info.focal_plane_unit_mm;
    if (info.pixel_x_dimension > 0) f *= static_cast<double>(width) / info.pixel_x_dimension;
    if (std::isfinite(f) && f > 0) return f;
  }
  return 0;
}

}  // namespace cloudforge::sfm::detail

#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif
