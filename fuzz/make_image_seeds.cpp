// Writes the image fuzzer's seed corpus into the folder given: small images of every type,
// encoding and layout our encoders produce (PNG 8/16-bit, 1-4 channels; TIFF strips and tiles,
// none/LZW/deflate, uint8/uint16/float32; JPEG grey and RGB; PGM/PPM 8/16-bit; EXR from our
// encoder and, through OpenEXR's API, HALF/UINT channels, tiles, mipmaps and every compression).
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <ImfTiledOutputFile.h>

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

// A 13 x 9 EXR of channels Z (`type`) and, with `colour`, HALF R, G, B: scanline, or tiled with
// 8 x 4 tiles and mipmaps. Written to a file, since OpenEXR's writers take a path.
void save_exr(const std::string& folder, const std::string& name, Imf::Compression compression,
              Imf::PixelType type, bool tiled, bool colour) {
  const int w = 13, h = 9;
  Imf::Header header(w, h);
  header.compression() = compression;
  std::vector<float> z(w * h);
  std::vector<std::uint16_t> rgb(w * h * 3, 0x3c00);  // half 1.0
  for (int i = 0; i < w * h; ++i) z[i] = 0.5f + 0.01f * float(i);
  std::vector<std::uint32_t> ids(z.begin(), z.end());
  Imf::FrameBuffer frame;
  header.channels().insert("Z", Imf::Channel(type));
  char* zbase =
      type == Imf::UINT ? reinterpret_cast<char*>(ids.data()) : reinterpret_cast<char*>(z.data());
  if (type == Imf::HALF) {  // 1.0 .. 2.0 in halves
    for (int i = 0; i < w * h; ++i) rgb[i] = static_cast<std::uint16_t>(0x3c00 + i);
    zbase = reinterpret_cast<char*>(rgb.data());
  }
  const std::size_t zsize = type == Imf::HALF ? 2 : 4;
  frame.insert("Z", Imf::Slice(type, zbase, zsize, zsize * w));
  if (colour) {
    const char* names[] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c) {
      header.channels().insert(names[c], Imf::Channel(Imf::HALF));
      frame.insert(names[c], Imf::Slice(Imf::HALF, reinterpret_cast<char*>(rgb.data() + c), 6,
                                        6 * std::size_t{w}));
    }
  }
  const std::string path = folder + "/" + name;
  try {
    if (!tiled) {
      Imf::OutputFile file(path.c_str(), header);
      file.setFrameBuffer(frame);
      file.writePixels(h);
      return;
    }
    header.setTileDescription(Imf::TileDescription(8, 4, Imf::MIPMAP_LEVELS));
    Imf::TiledOutputFile file(path.c_str(), header);
    file.setFrameBuffer(frame);
    for (int level = 0; level < file.numLevels(); ++level) {
      file.writeTiles(0, file.numXTiles(level) - 1, 0, file.numYTiles(level) - 1, level);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_image_seeds: %s: %s\n", name.c_str(), e.what());
  }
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
  save(dir, "depth.exr", encode_exr(pattern(6, 5, 1, PixelType::Float32)));
  save(dir, "rgba.exr", encode_exr(pattern(3, 3, 4, PixelType::Float32)));
  const Imf::Compression exr_codecs[] = {
      Imf::NO_COMPRESSION,   Imf::RLE_COMPRESSION,   Imf::ZIPS_COMPRESSION, Imf::ZIP_COMPRESSION,
      Imf::PIZ_COMPRESSION,  Imf::PXR24_COMPRESSION, Imf::B44_COMPRESSION,  Imf::B44A_COMPRESSION,
      Imf::DWAA_COMPRESSION, Imf::DWAB_COMPRESSION};
  for (const Imf::Compression c : exr_codecs) {
    const std::string n = std::to_string(static_cast<int>(c));
    save_exr(dir, "half_rgbz_c" + n + ".exr", c, Imf::HALF, false, true);
    save_exr(dir, "float_tiled_c" + n + ".exr", c, Imf::FLOAT, true, false);
  }
  save_exr(dir, "uint.exr", Imf::ZIP_COMPRESSION, Imf::UINT, false, false);
  return 0;
}
