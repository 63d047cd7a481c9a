#pragma once
// The per-format decoders and encoders behind io/image/image_io.hpp, and the checks they share
// (internal to io/).
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "cloudforge/core/image.hpp"
#include "cloudforge/io/image/image_io.hpp"

namespace cloudforge::io::detail {

// A zero-filled image of the given shape; throws IoError naming `name` for a zero or too large
// size (width * height above max_pixels, checked without overflow) or channels outside 1..4.
Image make_checked_image(std::string_view name, std::uint64_t width, std::uint64_t height,
                         std::uint64_t channels, PixelType type, std::uint64_t max_pixels);

// Throws IoError naming `name` unless a width x height image fits max_pixels (no overflow): the
// check that comes before a decoder allocates anything sized by the header.
void check_image_size(std::string_view name, std::uint64_t width, std::uint64_t height,
                      std::uint64_t max_pixels);

// Throws InvalidArgument("image", ...) for an empty image, channels outside 1..4 or a data size
// that differs from width * height * channels * sample size.
void check_image_consistent(const Image& image);

Image decode_png(std::span<const std::byte> bytes, std::string_view name, std::uint64_t max_pixels);
Image decode_tiff(std::span<const std::byte> bytes, std::string_view name,
                  std::uint64_t max_pixels);
Image decode_jpeg(std::span<const std::byte> bytes, std::string_view name,
                  std::uint64_t max_pixels);
Image decode_pnm(std::span<const std::byte> bytes, std::string_view name, std::uint64_t max_pixels);
Image decode_exr(std::span<const std::byte> bytes, std::string_view name, std::uint64_t max_pixels);

// A message buffer the C libraries' callbacks write into: fixed size, so filling it is safe on
// a path that longjmps (no destructor may be skipped).
struct CodecMessage {
  char text[256] = {};
  void set(const char* message);
  bool empty() const { return text[0] == '\0'; }
};

}  // namespace cloudforge::io::detail
