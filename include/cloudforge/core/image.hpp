#pragma once
// A 2D image of 1-4 channels of 8-bit, 16-bit or float pixels, rows top to bottom, interleaved.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace cloudforge {

enum class PixelType : std::uint8_t { UInt8, UInt16, Float32 };

std::size_t pixel_type_size(PixelType type);

struct Image {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uint32_t channels = 1;  // 1 to 4
  PixelType type = PixelType::UInt8;
  std::vector<std::byte> data;  // width * height * channels * pixel_type_size(type) bytes

  // An image of the given shape, zero-filled; throws InvalidArgument for channels outside 1..4.
  static Image make(std::uint32_t width, std::uint32_t height, std::uint32_t channels,
                    PixelType type);

  bool empty() const { return data.empty(); }
  std::size_t row_bytes() const {
    return static_cast<std::size_t>(width) * channels * pixel_type_size(type);
  }
  // Typed access to channel c of pixel (x, y); T must match `type`.
  template <typename T>
  T& at(std::uint32_t x, std::uint32_t y, std::uint32_t c = 0) {
    return reinterpret_cast<T*>(
        data.data())[(static_cast<std::size_t>(y) * width + x) * channels + c];
  }
  template <typename T>
  const T& at(std::uint32_t x, std::uint32_t y, std::uint32_t c = 0) const {
    return reinterpret_cast<const T*>(
        data.data())[(static_cast<std::size_t>(y) * width + x) * channels + c];
  }
};

}  // namespace cloudforge
