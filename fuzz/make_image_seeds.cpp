// Writes the image fuzzer's seed corpus into the folder given: small images of every type,
// encoding and layout our encoders produce (PNG 8/16-bit, 1-4 channels; TIFF strips and tiles,
// none/LZW/deflate, uint8/uint16/float32; JPEG grey and RGB; PGM/PPM 8/16-bit).
#include <cstdio>
#include <string>

#include "cloudforge/io/image/image_io.hpp"

using namespace cloudforge;

namespace {

Image pattern(std::uint32_t w, std::uint32_t h, std::uint32_t channels, PixelType type) {
  Image image = Image::make(w, h, channels, type);
  for (std::size_t i = 0; i < image.data.size(); ++i) {
    image.data[i] = static_cast<std::byte>((i * 37 + i / 7) & 0xff);
  }
  if (type == PixelType::Float32) {
    for (std::uint32_t y = 0; y < h; ++y) {
      for (std::uint32_t x = 0; x < w; ++x) image.at<float>(x, y) = 0.5f + 0.01f * float(x + y);
    }
  }
  return image;
}

void save(const std::string& folder, const std::string& name, const std::vector<std::byte>& b) {
  std::FILE* f = std::fopen((folder + "/" + name).c_str(), "wb");
  if (f == nullptr) return;
  std::fwrite(b.data(), 1, b.size(), f);
  std::fclose(f);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const std::string dir = argv[1];
  for (std::uint32_t c = 1; c <= 4; ++c) {
    save(dir, "u8_" + std::to_string(c) + ".png", encode_png(pattern(5, 3, c, PixelType::UInt8)));
  }
  save(dir, "u16.png", encode_png(pattern(6, 4, 1, PixelType::UInt16)));
  const TiffCompression codecs[] = {TiffCompression::None, TiffCompression::Lzw,
                                    TiffCompression::Deflate};
  const char* codec_names[] = {"none", "lzw", "deflate"};
  for (int k = 0; k < 3; ++k) {
    const ImageWriteOptions strips{.tiff_compression = codecs[k]};
    const ImageWriteOptions tiles{.tiff_compression = codecs[k], .tiff_tile = 16};
    const std::string n = codec_names[k];
    save(dir, "u16_" + n + ".tiff", encode_tiff(pattern(7, 5, 1, PixelType::UInt16), strips));
    save(dir, "rgb_" + n + "_tiled.tiff", encode_tiff(pattern(20, 18, 3, PixelType::UInt8), tiles));
    save(dir, "f32_" + n + ".tiff", encode_tiff(pattern(4, 4, 1, PixelType::Float32), strips));
  }
  save(dir, "grey.jpg", encode_jpeg(pattern(9, 9, 1, PixelType::UInt8)));
  save(dir, "rgb.jpg", encode_jpeg(pattern(17, 9, 3, PixelType::UInt8)));
  save(dir, "u16.pgm", encode_pnm(pattern(3, 2, 1, PixelType::UInt16)));
  save(dir, "u8.ppm", encode_pnm(pattern(3, 2, 3, PixelType::UInt8)));
  return 0;
}
