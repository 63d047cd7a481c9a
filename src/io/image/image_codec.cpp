// Shape checks shared by the image decoders and encoders.
#include "io/image/image_codec.hpp"

#include <cstdio>
#include <cstring>

#include "cloudforge/core/error.hpp"

namespace cloudforge::io::detail {

void check_image_size(std::string_view name, std::uint64_t width, std::uint64_t height,
                      std::uint64_t max_pixels) {
  const auto size = std::to_string(width) + " x " + std::to_string(height);
  if (width == 0 || height == 0)
    throw IoError(std::string(name), "image size " + size + " is empty");
  // width <= max_pixels and height <= max_pixels / width: no product that can overflow.
  if (width > max_pixels || height > max_pixels / width || width > UINT32_MAX ||
      height > UINT32_MAX) {
    throw IoError(std::string(name), "image size " + size + " exceeds the limit of " +
                                         std::to_string(max_pixels) + " pixels");
  }
}

Image make_checked_image(std::string_view name, std::uint64_t width, std::uint64_t height,
                         std::uint64_t channels, PixelType type, std::uint64_t max_pixels) {
  if (channels < 1 || channels > 4) {
    throw IoError(std::string(name),
                  std::to_string(channels) + " samples per pixel (1 to 4 are read)");
  }
  check_image_size(name, width, height, max_pixels);
  return Image::make(static_cast<std::uint32_t>(width), static_cast<std::uint32_t>(height),
                     static_cast<std::uint32_t>(channels), type);
}

void check_image_consistent(const Image& image) {
  if (image.width == 0 || image.height == 0) throw InvalidArgument("image", "is empty");
  if (image.channels < 1 || image.channels > 4) {
    throw InvalidArgument("image",
                          "channels must be 1 to 4, got " + std::to_string(image.channels));
  }
  const std::size_t expected = image.row_bytes() * image.height;
  if (image.data.size() != expected) {
    throw InvalidArgument("image", "holds " + std::to_string(image.data.size()) +
                                       " bytes, its shape needs " + std::to_string(expected));
  }
}

void CodecMessage::set(const char* message) {
  if (!empty()) return;  // the first message says what went wrong; later ones follow from it
  std::snprintf(text, sizeof text, "%s", message != nullptr ? message : "unknown error");
}

}  // namespace cloudforge::io::detail
