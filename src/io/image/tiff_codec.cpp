// TIFF through libtiff, over bytes in memory. libtiff reports errors by return value; its error
// and warning handlers are installed per file (TIFFOpenOptions), so messages go into our state,
// never to stderr, and libtiff's global handlers stay as the host program set them.
#include <tiffio.h>

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <cstring>

#include "cloudforge/core/error.hpp"
#include "io/image/image_codec.hpp"

namespace cloudforge::io::detail {
namespace {

struct TiffMemory {
  std::span<const std::byte> input;          // reading
  std::vector<std::byte>* output = nullptr;  // writing
  std::size_t position = 0;
  CodecMessage message;

  std::size_t size() const { return output != nullptr ? output->size() : input.size(); }
};

TiffMemory& memory(thandle_t handle) {
  return *static_cast<TiffMemory*>(handle);
}

tmsize_t read_proc(thandle_t handle, void* data, tmsize_t length) {
  TiffMemory& m = memory(handle);
  const std::byte* base = m.output != nullptr ? m.output->data() : m.input.data();
  if (length < 0 || m.position > m.size()) return 0;
  const std::size_t n =
      std::min<std::size_t>(static_cast<std::size_t>(length), m.size() - m.position);
  if (n > 0) std::memcpy(data, base + m.position, n);
  m.position += n;
  return static_cast<tmsize_t>(n);
}

tmsize_t write_proc(thandle_t handle, void* data, tmsize_t length) {
  TiffMemory& m = memory(handle);
  if (m.output == nullptr || length < 0) return -1;
  const auto n = static_cast<std::size_t>(length);
  try {
    if (m.position + n > m.output->size()) m.output->resize(m.position + n);
  } catch (const std::bad_alloc&) {
    return -1;
  }
  std::memcpy(m.output->data() + m.position, data, n);
  m.position += n;
  return length;
}

toff_t seek_proc(thandle_t handle, toff_t offset, int whence) {
  TiffMemory& m = memory(handle);
  std::uint64_t base = 0;
  if (whence == SEEK_CUR) base = m.position;
  if (whence == SEEK_END) base = m.size();
  const std::uint64_t target = base + offset;
  if (target < base || target > (std::uint64_t{1} << 40)) return static_cast<toff_t>(-1);
  m.position = static_cast<std::size_t>(target);
  return target;
}

int close_proc(thandle_t) {
  return 0;
}
toff_t size_proc(thandle_t handle) {
  return memory(handle).size();
}
int map_proc(thandle_t handle, void** base, toff_t* size) {
  TiffMemory& m = memory(handle);
  if (m.output != nullptr) return 0;  // only input is mapped
  *base = const_cast<std::byte*>(m.input.data());
  *size = m.input.size();
  return 1;
}
void unmap_proc(thandle_t, void*, toff_t) {}

int on_error(TIFF*, void* user, const char* module, const char* format, va_list args) {
  char text[200];
  std::vsnprintf(text, sizeof text, format, args);
  char full[256];
  std::snprintf(full, sizeof full, "%s%s%s", module != nullptr ? module : "",
                module != nullptr ? ": " : "", text);
  static_cast<TiffMemory*>(user)->message.set(full);
  return 1;
}
int on_warning(TIFF*, void*, const char*, const char*, va_list) {
  return 1;  // handled: unknown tags and the like say nothing about the pixels
}

struct TiffCloser {
  TIFF* tif;
  ~TiffCloser() {
    if (tif != nullptr) TIFFClose(tif);
  }
};

TIFF* open_tiff(const char* name, const char* mode, TiffMemory& m) {
  TIFFOpenOptions* opts = TIFFOpenOptionsAlloc();
  TIFFOpenOptionsSetErrorHandlerExtR(opts, on_error, &m);
  TIFFOpenOptionsSetWarningHandlerExtR(opts, on_warning, &m);
  TIFFOpenOptionsSetMaxSingleMemAlloc(opts, tmsize_t{256} << 20);
  TIFF* tif = TIFFClientOpenExt(name, mode, &m, read_proc, write_proc, seek_proc, close_proc,
                                size_proc, map_proc, unmap_proc, opts);
  TIFFOpenOptionsFree(opts);
  return tif;
}

[[noreturn]] void fail(std::string_view name, const TiffMemory& m, const std::string& what) {
  std::string message = "TIFF: " + what;
  if (!m.message.empty()) message += std::string(" (") + m.message.text + ")";
  throw IoError(std::string(name), message);
}

// The sample type from BitsPerSample and SampleFormat; fails for any other combination.
PixelType sample_type(std::string_view name, const TiffMemory& m, std::uint16_t bits,
                      std::uint16_t format) {
  if (bits == 8 && format == SAMPLEFORMAT_UINT) return PixelType::UInt8;
  if (bits == 16 && format == SAMPLEFORMAT_UINT) return PixelType::UInt16;
  if (bits == 32 && format == SAMPLEFORMAT_IEEEFP) return PixelType::Float32;
  static constexpr const char* kFormats[] = {"?", "unsigned", "signed", "float", "void"};
  fail(name, m,
       std::to_string(bits) + "-bit " + kFormats[format <= 4 ? format : 0] +
           " samples are not read (8/16-bit unsigned or 32-bit float only)");
}

// The image's layout checked against what we read; returns the zero-filled image.
Image checked_layout(TIFF* tif, std::string_view name, const TiffMemory& m,
                     std::uint64_t max_pixels) {
  std::uint32_t width = 0, height = 0;
  std::uint16_t bits = 1, samples = 1, format = SAMPLEFORMAT_UINT, photometric = 0;
  std::uint16_t planar = PLANARCONFIG_CONTIG, orientation = ORIENTATION_TOPLEFT, compression = 1;
  if (!TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &width) ||
      !TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &height)) {
    fail(name, m, "no image size");
  }
  TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &bits);
  TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &samples);
  TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, &format);
  TIFFGetFieldDefaulted(tif, TIFFTAG_PLANARCONFIG, &planar);
  TIFFGetFieldDefaulted(tif, TIFFTAG_ORIENTATION, &orientation);
  TIFFGetFieldDefaulted(tif, TIFFTAG_COMPRESSION, &compression);
  if (!TIFFGetField(tif, TIFFTAG_PHOTOMETRIC, &photometric)) fail(name, m, "no photometric tag");
  if (photometric == PHOTOMETRIC_PALETTE) {
    fail(name, m, "palette images are not read (store grey or RGB)");
  }
  if (photometric != PHOTOMETRIC_MINISBLACK && photometric != PHOTOMETRIC_RGB) {
    fail(name, m,
         "photometric interpretation " + std::to_string(photometric) +
             " is not read (grey or RGB only)");
  }
  if (photometric == PHOTOMETRIC_RGB && samples < 3) {
    fail(name, m, "RGB with " + std::to_string(samples) + " samples per pixel");
  }
  if (!TIFFIsCODECConfigured(compression)) {
    fail(name, m, "compression " + std::to_string(compression) + " is not supported");
  }
  if (planar != PLANARCONFIG_CONTIG && samples > 1) {
    fail(name, m, "separate colour planes are not read (interleaved samples only)");
  }
  if (orientation != ORIENTATION_TOPLEFT) {
    fail(name, m, "orientation " + std::to_string(orientation) + " is not read (top-left only)");
  }
  const PixelType type = sample_type(name, m, bits, format);
  return make_checked_image(name, width, height, samples, type, max_pixels);
}

void read_strips(TIFF* tif, std::string_view name, const TiffMemory& m, Image& image) {
  if (static_cast<std::uint64_t>(TIFFScanlineSize64(tif)) != image.row_bytes()) {
    fail(name, m, "unexpected scanline size");
  }
  std::uint32_t rows_per_strip = image.height;
  TIFFGetFieldDefaulted(tif, TIFFTAG_ROWSPERSTRIP, &rows_per_strip);
  rows_per_strip = std::clamp<std::uint32_t>(rows_per_strip, 1, image.height);
  const std::uint32_t strips = (image.height - 1) / rows_per_strip + 1;
  if (TIFFNumberOfStrips(tif) < strips) fail(name, m, "fewer strips than rows need");
  for (std::uint32_t s = 0; s < strips; ++s) {
    const std::uint32_t rows = std::min(rows_per_strip, image.height - s * rows_per_strip);
    const std::size_t bytes = rows * image.row_bytes();
    std::byte* dst = image.data.data() + std::size_t{s} * rows_per_strip * image.row_bytes();
    if (TIFFReadEncodedStrip(tif, s, dst, static_cast<tmsize_t>(bytes)) !=
        static_cast<tmsize_t>(bytes)) {
      fail(name, m, "strip " + std::to_string(s) + " cannot be decoded");
    }
  }
}

void read_tiles(TIFF* tif, std::string_view name, const TiffMemory& m, Image& image) {
  std::uint32_t tw = 0, th = 0;
  TIFFGetField(tif, TIFFTAG_TILEWIDTH, &tw);
  TIFFGetField(tif, TIFFTAG_TILELENGTH, &th);
  // Tiles beyond the image (rounded up to 16) or 1024 pixels only cost memory.
  auto tile_limit = [](std::uint32_t size) {
    return std::max<std::uint64_t>((size + 15) / 16 * 16, 1024);
  };
  if (tw == 0 || th == 0 || tw > tile_limit(image.width) || th > tile_limit(image.height)) {
    fail(
        name, m,
        "tile size " + std::to_string(tw) + " x " + std::to_string(th) + " does not fit the image");
  }
  const std::size_t pixel = image.channels * pixel_type_size(image.type);
  const std::size_t tile_bytes = std::size_t{tw} * th * pixel;
  if (static_cast<std::uint64_t>(TIFFTileSize64(tif)) != tile_bytes)
    fail(name, m, "unexpected tile size");
  std::vector<std::byte> tile(tile_bytes);
  for (std::uint32_t y = 0; y < image.height; y += th) {
    for (std::uint32_t x = 0; x < image.width; x += tw) {
      if (TIFFReadTile(tif, tile.data(), x, y, 0, 0) != static_cast<tmsize_t>(tile_bytes)) {
        fail(name, m,
             "tile at " + std::to_string(x) + ", " + std::to_string(y) + " cannot be decoded");
      }
      const std::size_t row = std::min(tw, image.width - x) * pixel;
      for (std::uint32_t r = 0; r < th && y + r < image.height; ++r) {
        std::memcpy(image.data.data() + (std::size_t{y + r} * image.width + x) * pixel,
                    tile.data() + std::size_t{r} * tw * pixel, row);
      }
    }
  }
}

}  // namespace

Image decode_tiff(std::span<const std::byte> bytes, std::string_view name,
                  std::uint64_t max_pixels) {
  TiffMemory m;
  m.input = bytes;
  const std::string file(name);
  TiffCloser closer{open_tiff(file.c_str(), "r", m)};
  if (closer.tif == nullptr) fail(name, m, "not a readable TIFF");
  Image image = checked_layout(closer.tif, name, m, max_pixels);
  if (TIFFIsTiled(closer.tif)) {
    read_tiles(closer.tif, name, m, image);
  } else {
    read_strips(closer.tif, name, m, image);
  }
  return image;
}

}  // namespace cloudforge::io::detail

namespace cloudforge {

using namespace io::detail;

std::vector<std::byte> encode_tiff(const Image& image, const ImageWriteOptions& options) {
  check_image_consistent(image);
  const std::uint32_t tile = options.tiff_tile;
  if (tile % 16 != 0 || tile > 4096) {
    throw InvalidArgument("tiff_tile", "must be 0 (strips) or a multiple of 16 up to 4096, got " +
                                           std::to_string(tile));
  }
  std::vector<std::byte> out;
  TiffMemory m;
  m.output = &out;
  TiffCloser closer{open_tiff("memory.tiff", "w", m)};
  TIFF* tif = closer.tif;
  auto check = [&](int ok) {
    if (ok <= 0) throw Error(std::string("TIFF: cannot encode (") + m.message.text + ")");
  };
  check(tif != nullptr);
  const bool is_float = image.type == PixelType::Float32;
  const auto channels = static_cast<std::uint16_t>(image.channels);
  TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, image.width);
  TIFFSetField(tif, TIFFTAG_IMAGELENGTH, image.height);
  TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE,
               static_cast<std::uint16_t>(8 * pixel_type_size(image.type)));
  TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, channels);
  TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, is_float ? SAMPLEFORMAT_IEEEFP : SAMPLEFORMAT_UINT);
  TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, channels >= 3 ? PHOTOMETRIC_RGB : PHOTOMETRIC_MINISBLACK);
  TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
  TIFFSetField(tif, TIFFTAG_ORIENTATION, ORIENTATION_TOPLEFT);
  if (channels == 2 || channels == 4) {
    const std::uint16_t extra[] = {EXTRASAMPLE_UNASSALPHA};
    TIFFSetField(tif, TIFFTAG_EXTRASAMPLES, 1, extra);
  }
  static constexpr std::uint16_t kCodes[] = {COMPRESSION_NONE, COMPRESSION_LZW,
                                             COMPRESSION_ADOBE_DEFLATE};
  TIFFSetField(tif, TIFFTAG_COMPRESSION, kCodes[static_cast<int>(options.tiff_compression)]);
  if (options.tiff_compression != TiffCompression::None) {
    TIFFSetField(tif, TIFFTAG_PREDICTOR, is_float ? PREDICTOR_FLOATINGPOINT : PREDICTOR_HORIZONTAL);
  }
  std::vector<std::byte> block;
  const std::size_t pixel = image.channels * pixel_type_size(image.type);
  if (tile == 0) {
    const std::uint32_t rows = TIFFDefaultStripSize(tif, 0);
    TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, rows);
    for (std::uint32_t y = 0, s = 0; y < image.height; y += rows, ++s) {
      block.assign(image.data.begin() + static_cast<std::ptrdiff_t>(y * image.row_bytes()),
                   image.data.begin() + static_cast<std::ptrdiff_t>(
                                            std::min(y + rows, image.height) * image.row_bytes()));
      check(TIFFWriteEncodedStrip(tif, s, block.data(), static_cast<tmsize_t>(block.size())) >= 0);
    }
  } else {
    TIFFSetField(tif, TIFFTAG_TILEWIDTH, tile);
    TIFFSetField(tif, TIFFTAG_TILELENGTH, tile);
    for (std::uint32_t y = 0; y < image.height; y += tile) {
      for (std::uint32_t x = 0; x < image.width; x += tile) {
        block.assign(std::size_t{tile} * tile * pixel, std::byte{0});  // edge tiles are padded
        const std::size_t row = std::min(tile, image.width - x) * pixel;
        for (std::uint32_t r = 0; r < tile && y + r < image.height; ++r) {
          std::memcpy(block.data() + std::size_t{r} * tile * pixel,
                      image.data.data() + (std::size_t{y + r} * image.width + x) * pixel, row);
        }
        check(TIFFWriteTile(tif, block.data(), x, y, 0, 0) >= 0);
      }
    }
  }
  check(TIFFWriteDirectory(tif));
  TIFFClose(tif);
  closer.tif = nullptr;
  return out;
}

}  // namespace cloudforge
