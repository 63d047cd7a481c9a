#pragma once
// Raster images (depth and colour frames, textures): PNG, TIFF, JPEG, binary PGM/PPM and OpenEXR,
// decoded by Debian's libpng, libtiff, libjpeg-turbo and OpenEXR 3.1 into the core Image (rows top
// to bottom, interleaved channels, samples in native byte order).
//
// What reads: PNG of any bit depth and colour type (palettes expanded to RGB/RGBA, grey below 8
// bits expanded to 8, 16-bit kept); TIFF with 8- or 16-bit unsigned or 32-bit float samples, 1 to
// 4 per pixel, interleaved, in strips or tiles, with any compression libtiff was built with (none,
// LZW, deflate, PackBits, ...), top-left orientation only; baseline and progressive JPEG as grey
// or RGB; PGM (P5) and PPM (P6) with maxval up to 65535 (big-endian samples above 255). Palette,
// bilevel, signed, 12-bit, CMYK or separate-plane images are refused with a clear error.
//
// OpenEXR (depth in metres from depth cameras and renderers): scanline and tiled files, single-
// or multi-part (the first part; its full-resolution level), any compression OpenEXR has, read
// as Float32 (HALF widened exactly, UINT converted to the nearest float: exact up to 2^24). The
// channels read, first match wins: a depth channel Z, depth or Depth (or the one channel named
// LAYER.Z / LAYER.depth, as Blender writes) as one channel; R, G, B (and A) as 3 (4) channels;
// luminance Y (without chroma); R alone; a file's only channel. Other channels are ignored. The
// image is the display window: the data window's pixels sit at their display coordinates (so
// camera intrinsics still apply to a cropped render), pixels outside it are 0, data outside the
// display window is dropped. Deep, subsampled and luminance/chroma images are refused. Every
// size is checked against max_pixels before anything is allocated; a corrupt or truncated file is
// one IoError naming the file and what was wrong (nothing is printed, nothing aborts).
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "cloudforge/core/image.hpp"
#include "cloudforge/core/named_values.hpp"

namespace cloudforge {

enum class ImageFormat : std::uint8_t { Png, Tiff, Jpeg, Pnm, Exr };
inline constexpr NamedValue<ImageFormat> kImageFormatNames[] = {{ImageFormat::Png, "png"},
                                                                {ImageFormat::Tiff, "tiff"},
                                                                {ImageFormat::Jpeg, "jpeg"},
                                                                {ImageFormat::Pnm, "pnm"},
                                                                {ImageFormat::Exr, "exr"}};

// The default ceiling on width * height: 2^28 pixels (16384 x 16384), 1 GiB as 8-bit RGBA.
inline constexpr std::uint64_t kDefaultMaxImagePixels = std::uint64_t{1} << 28;

struct ImageReadOptions {
  std::uint64_t max_pixels = kDefaultMaxImagePixels;  // pixels, >= 1: larger images are refused
};

// The format from the first bytes (PNG, TIFF either byte order, JPEG SOI, P5/P6, EXR's
// 76 2f 31 01); throws IoError
// naming `name` when they match none.
ImageFormat detect_image_format(std::span<const std::byte> bytes, std::string_view name);

// Reads an image file, format from its magic bytes. Throws IoError naming the file.
Image read_image(const std::string& path, const ImageReadOptions& options = {});
// The same from bytes in memory; `name` is used in error messages.
Image parse_image(std::span<const std::byte> bytes, std::string_view name,
                  const ImageReadOptions& options = {});

enum class TiffCompression : std::uint8_t { None, Lzw, Deflate };

struct ImageWriteOptions {
  int png_level = 6;                                            // zlib level 0..9 for PNG
  int jpeg_quality = 95;                                        // 1..100 for JPEG
  TiffCompression tiff_compression = TiffCompression::Deflate;  // with the horizontal predictor
  std::uint32_t tiff_tile = 0;  // pixels, 0 = strips, else a multiple of 16: square tiles
  bool force = false;           // replace a read-only target
};

// Encoders to bytes in memory. PNG: 8- or 16-bit, 1 to 4 channels (grey, grey+alpha, RGB, RGBA).
// TIFF: every Image type, 1 to 4 channels. JPEG: 8-bit grey or RGB. PGM/PPM: 8- or 16-bit, 1 or 3
// channels. OpenEXR: Float32 of 1 channel (written as Z), 3 (R, G, B) or 4 (R, G, B, A), FLOAT
// samples, ZIP compression, so every bit (NaN payloads, infinities, -0) reads back. Throw
// InvalidArgument for an image the format cannot hold, an empty or inconsistent
// image, or options out of range.
std::vector<std::byte> encode_png(const Image& image, const ImageWriteOptions& options = {});
std::vector<std::byte> encode_tiff(const Image& image, const ImageWriteOptions& options = {});
std::vector<std::byte> encode_jpeg(const Image& image, const ImageWriteOptions& options = {});
std::vector<std::byte> encode_pnm(const Image& image);
std::vector<std::byte> encode_exr(const Image& image);

// Writes an image in the format given by the extension (.png, .tif/.tiff, .jpg/.jpeg, .pgm/.ppm,
// .exr, case-insensitive). Atomic: the target is replaced only after a complete write. Throws
// IoError for an unknown extension or a failed write, InvalidArgument as the encoders do.
void write_image(const std::string& path, const Image& image,
                 const ImageWriteOptions& options = {});

}  // namespace cloudforge
