#include "cloudforge/core/image.hpp"

#include "cloudforge/core/error.hpp"

namespace cloudforge {

std::size_t pixel_type_size(PixelType type) {
  switch (type) {
    case PixelType::UInt8:
      return 1;
    case PixelType::UInt16:
      return 2;
    case PixelType::Float32:
      return 4;
  }
  return 0;
}

Image Image::make(std::uint32_t width, std::uint32_t height, std::uint32_t channels,
                  PixelType type) {
  if (channels < 1 || channels > 4) {
    throw InvalidArgument("channels", "must be 1 to 4, got " + std::to_string(channels));
  }
  Image image;
  image.width = width;
  image.height = height;
  image.channels = channels;
  image.type = type;
  image.data.assign(image.row_bytes() * height, std::byte{0});
  return image;
}

}  // namespace cloudforge
