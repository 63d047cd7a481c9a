// Binary PGM (P5) and PPM (P6): a text header (magic, width, height, maxval, '#' comments), one
// whitespace byte, then samples, one byte each for maxval < 256, else two, big-endian.
#include <cstring>

#include "cloudforge/core/error.hpp"
#include "io/image/image_codec.hpp"

namespace cloudforge::io::detail {
namespace {

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

// The next header number at `pos` (skipping whitespace and comments); throws IoError at its byte.
std::uint64_t header_number(std::span<const std::byte> bytes, std::size_t& pos,
                            std::string_view name, const char* what) {
  auto at = [&](std::size_t i) { return static_cast<char>(bytes[i]); };
  while (pos < bytes.size() && (is_space(at(pos)) || at(pos) == '#')) {
    if (at(pos) == '#') {
      while (pos < bytes.size() && at(pos) != '\n') ++pos;
    } else {
      ++pos;
    }
  }
  const std::size_t start = pos;
  std::uint64_t value = 0;
  while (pos < bytes.size() && at(pos) >= '0' && at(pos) <= '9' && pos - start < 10) {
    value = value * 10 + static_cast<std::uint64_t>(at(pos) - '0');
    ++pos;
  }
  if (pos == start || (pos < bytes.size() && !is_space(at(pos)))) {
    throw IoError(std::string(name), PositionKind::Byte, start,
                  std::string("PNM: bad or missing ") + what);
  }
  return value;
}

}  // namespace

Image decode_pnm(std::span<const std::byte> bytes, std::string_view name,
                 std::uint64_t max_pixels) {
  const std::string file(name);
  if (bytes.size() < 2 || static_cast<char>(bytes[0]) != 'P' ||
      (static_cast<char>(bytes[1]) != '5' && static_cast<char>(bytes[1]) != '6')) {
    throw IoError(file, "PNM: not a binary PGM (P5) or PPM (P6) file");
  }
  const std::uint64_t channels = static_cast<char>(bytes[1]) == '5' ? 1 : 3;
  std::size_t pos = 2;
  const std::uint64_t width = header_number(bytes, pos, name, "width");
  const std::uint64_t height = header_number(bytes, pos, name, "height");
  const std::uint64_t maxval = header_number(bytes, pos, name, "maxval");
  if (maxval == 0 || maxval > 65535) {
    throw IoError(file, "PNM: maxval " + std::to_string(maxval) + " is outside 1..65535");
  }
  ++pos;  // the single whitespace byte before the samples
  const PixelType type = maxval > 255 ? PixelType::UInt16 : PixelType::UInt8;
  // Size checked against the bytes present first: a 12-byte file cannot claim 2^28 pixels.
  const std::uint64_t sample = type == PixelType::UInt16 ? 2 : 1;
  const std::uint64_t available = pos <= bytes.size() ? bytes.size() - pos : 0;
  if (width != 0 && height != 0 && width <= max_pixels && height <= max_pixels / width &&
      width * height * channels * sample > available) {
    throw IoError(file, PositionKind::Byte, bytes.size(),
                  "PNM: file truncated: " + std::to_string(width) + " x " + std::to_string(height) +
                      " pixels need " + std::to_string(width * height * channels * sample) +
                      " sample bytes, " + std::to_string(available) + " present");
  }
  Image image = make_checked_image(name, width, height, channels, type, max_pixels);
  const std::byte* src = bytes.data() + pos;
  if (type == PixelType::UInt8) {
    std::memcpy(image.data.data(), src, image.data.size());
  } else {
    auto* dst = reinterpret_cast<std::uint16_t*>(image.data.data());
    for (std::size_t i = 0; i < image.data.size() / 2; ++i) {
      dst[i] = static_cast<std::uint16_t>((std::to_integer<unsigned>(src[2 * i]) << 8) |
                                          std::to_integer<unsigned>(src[2 * i + 1]));
    }
  }
  return image;
}

}  // namespace cloudforge::io::detail

namespace cloudforge {

std::vector<std::byte> encode_pnm(const Image& image) {
  io::detail::check_image_consistent(image);
  if (image.type == PixelType::Float32 || (image.channels != 1 && image.channels != 3)) {
    throw InvalidArgument("image", "PGM/PPM hold 8- or 16-bit grey or RGB images");
  }
  const bool wide = image.type == PixelType::UInt16;
  const std::string header = std::string(image.channels == 1 ? "P5\n" : "P6\n") +
                             std::to_string(image.width) + " " + std::to_string(image.height) +
                             "\n" + (wide ? "65535" : "255") + "\n";
  std::vector<std::byte> out(header.size() + image.data.size());
  std::memcpy(out.data(), header.data(), header.size());
  std::byte* dst = out.data() + header.size();
  if (!wide) {
    std::memcpy(dst, image.data.data(), image.data.size());
  } else {
    const auto* src = reinterpret_cast<const std::uint16_t*>(image.data.data());
    for (std::size_t i = 0; i < image.data.size() / 2; ++i) {
      dst[2 * i] = static_cast<std::byte>(src[i] >> 8);
      dst[2 * i + 1] = static_cast<std::byte>(src[i] & 0xff);
    }
  }
  return out;
}

}  // namespace cloudforge
