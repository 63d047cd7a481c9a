#pragma once
// Hand-built image files for the image reader tests: a baseline TIFF of any layout (to reach
// what our encoder never writes: big-endian, palettes, odd bit depths) and PNG chunks with valid
// CRCs (to reach the size checks behind them).
#include <cstdint>
#include <string>
#include <vector>

namespace cloudforge::test {

struct TiffSpec {
  std::uint32_t width = 2, height = 2;
  std::uint16_t bits = 16, samples = 1, photometric = 1, sample_format = 1;
  bool big_endian = true;
  bool colormap = false;  // a 3 x 2^bits ColorMap (grey ramp) after the pixels
  std::string pixels;     // the one uncompressed strip, as stored (the file's byte order)
};

// An uncompressed single-strip TIFF with the given tags.
inline std::string make_tiff(const TiffSpec& s) {
  std::string out;
  auto put16 = [&](std::uint32_t v) {
    const char b[2] = {char(v & 0xff), char((v >> 8) & 0xff)};
    out += s.big_endian ? std::string{b[1], b[0]} : std::string{b[0], b[1]};
  };
  auto put32 = [&](std::uint32_t v) {
    if (s.big_endian) {
      put16(v >> 16), put16(v & 0xffff);
    } else {
      put16(v & 0xffff), put16(v >> 16);
    }
  };
  out += s.big_endian ? "MM" : "II";
  put16(42);
  put32(8);
  struct Entry {
    std::uint16_t tag, type;
    std::uint32_t value;
  };
  const std::uint16_t count = s.colormap ? 11 : 10;
  const std::uint32_t data_offset = 8 + 2 + count * 12u + 4;
  const auto map_offset = static_cast<std::uint32_t>(data_offset + s.pixels.size());
  const Entry all[] = {{256, 4, s.width},
                       {257, 4, s.height},
                       {258, 3, s.bits},
                       {259, 3, 1},
                       {262, 3, s.photometric},
                       {273, 4, data_offset},
                       {277, 3, s.samples},
                       {278, 4, s.height},
                       {279, 4, static_cast<std::uint32_t>(s.pixels.size())},
                       {320, 3, map_offset},
                       {339, 3, s.sample_format}};
  put16(count);
  for (const Entry& e : all) {
    if (e.tag == 320 && !s.colormap) continue;
    const std::uint32_t n = e.tag == 320 ? 3u << s.bits : 1u;
    put16(e.tag), put16(e.type), put32(n);
    if (n > 1) {
      put32(e.value);
    } else if (e.type == 3) {
      put16(e.value), put16(0);  // a SHORT sits in the first two bytes of the field
    } else {
      put32(e.value);
    }
  }
  put32(0);
  out += s.pixels;
  if (s.colormap) {
    for (std::uint32_t i = 0; i < (3u << s.bits); ++i) put16((i % (1u << s.bits)) * 257);
  }
  return out;
}

inline std::uint32_t crc32(const std::string& bytes) {
  std::uint32_t c = 0xffffffffu;
  for (unsigned char b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return ~c;
}

inline std::string be32(std::uint32_t v) {
  return {char(v >> 24), char((v >> 16) & 0xff), char((v >> 8) & 0xff), char(v & 0xff)};
}

// One PNG chunk: length, type, data, CRC over type + data.
inline std::string png_chunk(const std::string& type, const std::string& data) {
  return be32(static_cast<std::uint32_t>(data.size())) + type + data + be32(crc32(type + data));
}

// A PNG signature and IHDR claiming width x height (8-bit grey), then an empty IDAT.
inline std::string png_header_only(std::uint32_t width, std::uint32_t height) {
  return std::string("\x89PNG\r\n\x1a\n", 8) +
         png_chunk("IHDR", be32(width) + be32(height) + std::string("\x08\x00\x00\x00\x00", 5)) +
         png_chunk("IDAT", "");
}

}  // namespace cloudforge::test
