// PNG through libpng. libpng reports errors by longjmp: each setjmp sits in a function whose
// locals are all trivially destructible, every buffer lives in a state object owned by the caller,
// and the callbacks copy the message into a fixed buffer, so a longjmp skips no destructor and
// nothing is printed. Warnings (an odd iCCP profile, ...) are dropped: the pixels are what matter.
#include <png.h>

#include <algorithm>
#include <bit>
#include <cstring>

#include "cloudforge/core/error.hpp"
#include "io/image/image_codec.hpp"

namespace cloudforge::io::detail {
namespace {

constexpr bool kLittleEndian = std::endian::native == std::endian::little;

struct PngState {
  CodecMessage message;
  std::span<const std::byte> input;
  std::size_t offset = 0;
  std::vector<std::byte>* output = nullptr;
  bool out_of_memory = false;
  std::vector<png_bytep> rows;
  Image image;
  std::string_view name;
  std::uint64_t max_pixels = 0;
};

PngState* state_of(png_structp png) {
  return static_cast<PngState*>(png_get_error_ptr(png));
}

[[noreturn]] void on_error(png_structp png, png_const_charp message) {
  state_of(png)->message.set(message);
  png_longjmp(png, 1);
}

void on_warning(png_structp, png_const_charp) {}

void read_bytes(png_structp png, png_bytep data, png_size_t length) {
  auto* state = static_cast<PngState*>(png_get_io_ptr(png));
  if (length > state->input.size() - state->offset) png_error(png, "file truncated");
  std::memcpy(data, state->input.data() + state->offset, length);
  state->offset += length;
}

void write_bytes(png_structp png, png_bytep data, png_size_t length) {
  auto* state = static_cast<PngState*>(png_get_io_ptr(png));
  try {
    const auto* p = reinterpret_cast<const std::byte*>(data);
    state->output->insert(state->output->end(), p, p + length);
  } catch (const std::bad_alloc&) {
    state->out_of_memory = true;
  }
  if (state->out_of_memory) png_error(png, "out of memory");
}

void flush_bytes(png_structp) {}

void set_rows(PngState& state, std::byte* base, std::size_t row_bytes, std::uint32_t height) {
  state.rows.resize(height);
  for (std::uint32_t y = 0; y < height; ++y) {
    state.rows[y] = reinterpret_cast<png_bytep>(base + y * row_bytes);
  }
}

// Returns false after a libpng error (the message is in state).
bool read_png(png_structp png, png_infop info, PngState& state) {
  if (setjmp(png_jmpbuf(png))) return false;
  const auto limit =
      static_cast<png_uint_32>(std::min<std::uint64_t>(state.max_pixels, 0x7fffffff));
  png_set_user_limits(png, limit, limit);
  png_set_chunk_malloc_max(png, 8u << 20);  // ancillary chunks (iCCP, zTXt): no decompression bombs
  png_set_read_fn(png, &state, read_bytes);
  png_read_info(png, info);
  // Before png_read_update_info: it allocates row buffers sized by the header's width.
  check_image_size(state.name, png_get_image_width(png, info), png_get_image_height(png, info),
                   state.max_pixels);
  const int color_type = png_get_color_type(png, info);
  const int bit_depth = png_get_bit_depth(png, info);
  if (color_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  if (color_type == PNG_COLOR_TYPE_GRAY && bit_depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (bit_depth == 16 && kLittleEndian) png_set_swap(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  const int depth = png_get_bit_depth(png, info);
  state.image =
      make_checked_image(state.name, png_get_image_width(png, info),
                         png_get_image_height(png, info), png_get_channels(png, info),
                         depth == 16 ? PixelType::UInt16 : PixelType::UInt8, state.max_pixels);
  if (png_get_rowbytes(png, info) != state.image.row_bytes()) png_error(png, "unexpected row size");
  set_rows(state, state.image.data.data(), state.image.row_bytes(), state.image.height);
  png_read_image(png, state.rows.data());
  png_read_end(png, nullptr);
  return true;
}

bool write_png(png_structp png, png_infop info, PngState& state, const Image& image, int level) {
  if (setjmp(png_jmpbuf(png))) return false;
  static constexpr int kColorTypes[] = {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA,
                                        PNG_COLOR_TYPE_RGB, PNG_COLOR_TYPE_RGB_ALPHA};
  png_set_write_fn(png, &state, write_bytes, flush_bytes);
  png_set_compression_level(png, level);
  png_set_IHDR(png, info, image.width, image.height, image.type == PixelType::UInt16 ? 16 : 8,
               kColorTypes[image.channels - 1], PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (image.type == PixelType::UInt16 && kLittleEndian) png_set_swap(png);
  // libpng takes non-const row pointers but only reads them when writing.
  set_rows(state, const_cast<std::byte*>(image.data.data()), image.row_bytes(), image.height);
  png_write_image(png, state.rows.data());
  png_write_end(png, nullptr);
  return true;
}

}  // namespace

Image decode_png(std::span<const std::byte> bytes, std::string_view name,
                 std::uint64_t max_pixels) {
  PngState state;
  state.input = bytes;
  state.name = name;
  state.max_pixels = max_pixels;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &state, on_error, on_warning);
  png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
  struct Guard {
    png_structp* png;
    png_infop* info;
    ~Guard() { png_destroy_read_struct(png, info, nullptr); }
  } guard{&png, &info};
  if (info == nullptr) throw IoError(std::string(name), "PNG: cannot initialise libpng");
  if (!read_png(png, info, state))
    throw IoError(std::string(name), std::string("PNG: ") + state.message.text);
  return std::move(state.image);
}

}  // namespace cloudforge::io::detail

namespace cloudforge {

using namespace io::detail;

std::vector<std::byte> encode_png(const Image& image, const ImageWriteOptions& options) {
  check_image_consistent(image);
  if (image.type == PixelType::Float32) {
    throw InvalidArgument("image", "PNG holds 8- and 16-bit samples, not float32 (use TIFF)");
  }
  if (options.png_level < 0 || options.png_level > 9) {
    throw InvalidArgument("png_level", "must be 0 to 9, got " + std::to_string(options.png_level));
  }
  std::vector<std::byte> out;
  PngState state;
  state.output = &out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &state, on_error, on_warning);
  png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
  struct Guard {
    png_structp* png;
    png_infop* info;
    ~Guard() { png_destroy_write_struct(png, info); }
  } guard{&png, &info};
  if (info == nullptr) throw Error("PNG: cannot initialise libpng");
  if (!write_png(png, info, state, image, options.png_level)) {
    if (state.out_of_memory) throw std::bad_alloc();
    throw Error(std::string("PNG: ") + state.message.text);
  }
  return out;
}

}  // namespace cloudforge
