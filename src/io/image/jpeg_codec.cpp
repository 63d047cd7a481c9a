// JPEG through libjpeg-turbo. Its fatal errors longjmp out of error_exit: as with libpng, the
// setjmp sits in a function with only trivially destructible locals and every buffer belongs to
// the caller. Warnings (corrupt data that libjpeg would paper over with grey) are errors here:
// a depth or colour frame with invented pixels is worse than none.
#include <csetjmp>
#include <cstdio>

#include <jpeglib.h>

#include "cloudforge/core/error.hpp"
#include "io/image/image_codec.hpp"

namespace cloudforge::io::detail {
namespace {

struct JpegError {
  jpeg_error_mgr manager;  // first: libjpeg hands back a pointer to it
  std::jmp_buf jump;
  CodecMessage message;
};

JpegError& error_of(j_common_ptr info) {
  return *reinterpret_cast<JpegError*>(info->err);
}

void remember_message(j_common_ptr info) {
  char text[JMSG_LENGTH_MAX];
  (*info->err->format_message)(info, text);
  error_of(info).message.set(text);
}

[[noreturn]] void on_error_exit(j_common_ptr info) {
  remember_message(info);
  std::longjmp(error_of(info).jump, 1);
}

void on_emit_message(j_common_ptr info, int level) {
  if (level < 0) on_error_exit(info);  // a warning: the data is corrupt
}

void on_output_message(j_common_ptr) {}

void install_handlers(JpegError& error) {
  jpeg_std_error(&error.manager);
  error.manager.error_exit = on_error_exit;
  error.manager.emit_message = on_emit_message;
  error.manager.output_message = on_output_message;
}

struct JpegReadState {
  jpeg_decompress_struct info;
  JpegError error;
  Image image;
  std::string_view name;
  std::uint64_t max_pixels = 0;
  bool created = false;
};

bool read_jpeg(JpegReadState& s, std::span<const std::byte> bytes) {
  if (setjmp(s.error.jump)) return false;
  jpeg_create_decompress(&s.info);
  s.created = true;
  s.info.mem->max_memory_to_use = std::size_t{1} << 30;
  jpeg_mem_src(&s.info, reinterpret_cast<const unsigned char*>(bytes.data()),
               static_cast<unsigned long>(bytes.size()));
  if (jpeg_read_header(&s.info, TRUE) != JPEG_HEADER_OK) {
    s.error.message.set("no image in the file");
    return false;
  }
  if (s.info.jpeg_color_space == JCS_CMYK || s.info.jpeg_color_space == JCS_YCCK) {
    s.error.message.set("CMYK images are not read (grey or RGB only)");
    return false;
  }
  s.info.out_color_space = s.info.num_components == 1 ? JCS_GRAYSCALE : JCS_RGB;
  // Checked before libjpeg allocates anything for the frame (jpeg_start_decompress does).
  s.image = make_checked_image(s.name, s.info.image_width, s.info.image_height,
                               s.info.num_components == 1 ? 1 : 3, PixelType::UInt8, s.max_pixels);
  jpeg_start_decompress(&s.info);
  if (s.info.output_width != s.image.width || s.info.output_height != s.image.height ||
      static_cast<std::uint32_t>(s.info.output_components) != s.image.channels) {
    s.error.message.set("unexpected output shape");
    return false;
  }
  while (s.info.output_scanline < s.info.output_height) {
    JSAMPROW row = reinterpret_cast<JSAMPROW>(s.image.data.data() +
                                              s.info.output_scanline * s.image.row_bytes());
    jpeg_read_scanlines(&s.info, &row, 1);
  }
  jpeg_finish_decompress(&s.info);
  return true;
}

struct JpegWriteState {
  jpeg_compress_struct info;
  JpegError error;
  unsigned char* buffer = nullptr;  // malloc'ed by libjpeg's memory destination
  unsigned long size = 0;
  bool created = false;
};

bool write_jpeg(JpegWriteState& s, const Image& image, int quality) {
  if (setjmp(s.error.jump)) return false;
  jpeg_create_compress(&s.info);
  s.created = true;
  jpeg_mem_dest(&s.info, &s.buffer, &s.size);
  s.info.image_width = image.width;
  s.info.image_height = image.height;
  s.info.input_components = static_cast<int>(image.channels);
  s.info.in_color_space = image.channels == 1 ? JCS_GRAYSCALE : JCS_RGB;
  jpeg_set_defaults(&s.info);
  jpeg_set_quality(&s.info, quality, TRUE);
  jpeg_start_compress(&s.info, TRUE);
  while (s.info.next_scanline < s.info.image_height) {
    auto* row = const_cast<JSAMPROW>(reinterpret_cast<const JSAMPLE*>(
        image.data.data() + s.info.next_scanline * image.row_bytes()));
    jpeg_write_scanlines(&s.info, &row, 1);
  }
  jpeg_finish_compress(&s.info);
  return true;
}

}  // namespace

Image decode_jpeg(std::span<const std::byte> bytes, std::string_view name,
                  std::uint64_t max_pixels) {
  JpegReadState state;
  state.name = name;
  state.max_pixels = max_pixels;
  state.info.err = &state.error.manager;
  install_handlers(state.error);
  struct Guard {
    JpegReadState& s;
    ~Guard() {
      if (s.created) jpeg_destroy_decompress(&s.info);
    }
  } guard{state};
  if (!read_jpeg(state, bytes)) {
    throw IoError(std::string(name), std::string("JPEG: ") + state.error.message.text);
  }
  return std::move(state.image);
}

}  // namespace cloudforge::io::detail

namespace cloudforge {

using namespace io::detail;

std::vector<std::byte> encode_jpeg(const Image& image, const ImageWriteOptions& options) {
  check_image_consistent(image);
  if (image.type != PixelType::UInt8 || (image.channels != 1 && image.channels != 3)) {
    throw InvalidArgument("image", "JPEG holds 8-bit grey or RGB images");
  }
  if (options.jpeg_quality < 1 || options.jpeg_quality > 100) {
    throw InvalidArgument("jpeg_quality",
                          "must be 1 to 100, got " + std::to_string(options.jpeg_quality));
  }
  JpegWriteState state;
  state.info.err = &state.error.manager;
  install_handlers(state.error);
  struct Guard {
    JpegWriteState& s;
    ~Guard() {
      if (s.created) jpeg_destroy_compress(&s.info);
      std::free(s.buffer);
    }
  } guard{state};
  if (!write_jpeg(state, image, options.jpeg_quality)) {
    throw Error(std::string("JPEG: cannot encode (") + state.error.message.text + ")");
  }
  const auto* p = reinterpret_cast<const std::byte*>(state.buffer);
  return {p, p + state.size};
}

}  // namespace cloudforge
