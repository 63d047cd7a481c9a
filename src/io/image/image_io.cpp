// Format detection by magic bytes, file reading and atomic writing for io/image/image_io.hpp.
#include "cloudforge/io/image/image_io.hpp"

#include <cstring>
#include <filesystem>

#include "cloudforge/core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/image/image_codec.hpp"
#include "io/mapped_file.hpp"
#include "io/text_scan.hpp"

namespace cloudforge {
namespace {

bool starts_with(std::span<const std::byte> bytes, std::string_view magic) {
  return bytes.size() >= magic.size() && std::memcmp(bytes.data(), magic.data(), magic.size()) == 0;
}

}  // namespace

ImageFormat detect_image_format(std::span<const std::byte> bytes, std::string_view name) {
  if (starts_with(bytes, "\x89PNG\r\n\x1a\n")) return ImageFormat::Png;
  if (starts_with(bytes, "II*\0") || starts_with(bytes, "MM\0*") || starts_with(bytes, "II+\0") ||
      starts_with(bytes, "MM\0+")) {
    return ImageFormat::Tiff;  // classic and BigTIFF, either byte order
  }
  if (starts_with(bytes, "\xff\xd8\xff")) return ImageFormat::Jpeg;
  if (starts_with(bytes, "P5") || starts_with(bytes, "P6")) return ImageFormat::Pnm;
  if (starts_with(bytes, "\x76\x2f\x31\x01")) return ImageFormat::Exr;
  if (bytes.empty()) throw IoError(std::string(name), "empty file");
  throw IoError(std::string(name), "not a PNG, TIFF, JPEG, binary PGM/PPM or OpenEXR image");
}

Image parse_image(std::span<const std::byte> bytes, std::string_view name,
                  const ImageReadOptions& options) {
  if (options.max_pixels < 1) throw InvalidArgument("max_pixels", "must be >= 1, got 0");
  switch (detect_image_format(bytes, name)) {
    case ImageFormat::Png:
      return io::detail::decode_png(bytes, name, options.max_pixels);
    case ImageFormat::Tiff:
      return io::detail::decode_tiff(bytes, name, options.max_pixels);
    case ImageFormat::Jpeg:
      return io::detail::decode_jpeg(bytes, name, options.max_pixels);
    case ImageFormat::Pnm:
      return io::detail::decode_pnm(bytes, name, options.max_pixels);
    case ImageFormat::Exr:
      return io::detail::decode_exr(bytes, name, options.max_pixels);
  }
  throw IoError(std::string(name), "unknown image format");
}

Image read_image(const std::string& path, const ImageReadOptions& options) {
  const io::detail::MappedFile file(path);
  return parse_image(file.bytes(), path, options);
}

void write_image(const std::string& path, const Image& image, const ImageWriteOptions& options) {
  const std::string ext = io::detail::lowercase(std::filesystem::path(path).extension().string());
  std::vector<std::byte> bytes;
  if (ext == ".png") {
    bytes = encode_png(image, options);
  } else if (ext == ".tif" || ext == ".tiff") {
    bytes = encode_tiff(image, options);
  } else if (ext == ".jpg" || ext == ".jpeg") {
    bytes = encode_jpeg(image, options);
  } else if (ext == ".pgm" || ext == ".ppm") {
    if ((ext == ".pgm") != (image.channels == 1)) {
      throw InvalidArgument("image", ext + " holds " + (ext == ".pgm" ? "1" : "3") +
                                         " channels, the image has " +
                                         std::to_string(image.channels));
    }
    bytes = encode_pnm(image);
  } else if (ext == ".exr") {
    bytes = encode_exr(image);
  } else {
    throw IoError(
        path, "unknown image extension '" + ext + "' (.png .tif .tiff .jpg .jpeg .pgm .ppm .exr)");
  }
  io::detail::AtomicFile out(path, {.force = options.force});
  out.write(bytes.data(), bytes.size());
  out.commit();
}

}  // namespace cloudforge
