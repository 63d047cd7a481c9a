// Broken, truncated, hostile and unsupported images: one IoError naming the file, never a crash,
// an abort or an allocation the file's size does not justify.
#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/image/image_io.hpp"
#include "io/image_test_files.hpp"

using namespace cloudforge;

namespace {

std::span<const std::byte> span_of(const std::string& s) {
  return std::as_bytes(std::span(s.data(), s.size()));
}

// The message of the IoError parsing `bytes` throws (fails the test when nothing is thrown).
std::string error_of(const std::string& bytes, std::uint64_t max_pixels = kDefaultMaxImagePixels) {
  try {
    parse_image(span_of(bytes), "bad.img", {.max_pixels = max_pixels});
  } catch (const IoError& e) {
    EXPECT_EQ(e.file(), "bad.img");
    return e.what();
  }
  ADD_FAILURE() << "no IoError for " << bytes.size() << " bytes";
  return {};
}

std::string as_string(const std::vector<std::byte>& bytes) {
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

Image gradient(std::uint32_t w, std::uint32_t h, std::uint32_t c, PixelType type) {
  Image image = Image::make(w, h, c, type);
  for (std::size_t i = 0; i < image.data.size(); ++i) image.data[i] = std::byte(i * 13 % 251);
  return image;
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

}  // namespace

TEST(ImageBadInput, EmptyAndUnknownBytes) {
  EXPECT_TRUE(contains(error_of(""), "empty file"));
  EXPECT_TRUE(contains(error_of("GIF89a......"), "not a PNG, TIFF, JPEG"));
}

TEST(ImageBadInput, EveryTruncationIsOneIoError) {
  const Image rgb = gradient(33, 17, 3, PixelType::UInt8);
  const Image depth = gradient(33, 17, 1, PixelType::UInt16);
  const std::pair<const char*, std::string> files[] = {
      {"png", as_string(encode_png(depth))},
      {"tiff", as_string(encode_tiff(depth))},
      {"tiff tiled", as_string(encode_tiff(rgb, {.tiff_tile = 16}))},
      {"jpeg", as_string(encode_jpeg(rgb))},
      {"pgm", as_string(encode_pnm(depth))}};
  for (const auto& [format, bytes] : files) {
    SCOPED_TRACE(format);
    const Image whole = parse_image(span_of(bytes), "whole");
    for (std::size_t cut = 1; cut < bytes.size(); cut += 1 + bytes.size() / 97) {
      try {
        // A cut that only drops what the pixels do not need (TIFF's trailing IFD link) may
        // still read, but only as the whole image.
        EXPECT_TRUE(parse_image(span_of(bytes.substr(0, cut)), "bad.img").data == whole.data)
            << "cut at " << cut;
      } catch (const IoError& e) {
        EXPECT_EQ(e.file(), "bad.img");
      }
    }
    error_of(bytes.substr(0, bytes.size() / 2));
  }
}

TEST(ImageBadInput, CorruptPngDataFailsItsChecksum) {
  std::string png = as_string(encode_png(gradient(20, 20, 1, PixelType::UInt8)));
  png[png.size() / 2] = static_cast<char>(png[png.size() / 2] ^ 0x5a);
  EXPECT_TRUE(contains(error_of(png), "PNG: "));
}

TEST(ImageBadInput, CorruptJpegIsAnErrorNotGreyPixels) {
  std::string jpeg = as_string(encode_jpeg(gradient(64, 64, 3, PixelType::UInt8)));
  // Replace the entropy-coded data's second half by a marker libjpeg cannot use.
  jpeg.replace(jpeg.size() / 2, 4, "\xff\xd9\xff\xd9");
  EXPECT_TRUE(contains(error_of(jpeg), "JPEG: "));
}

TEST(ImageBadInput, AbsurdSizesAreRefusedBeforeAllocating) {
  EXPECT_TRUE(contains(error_of(test::png_header_only(0x7fffffff, 0x7fffffff)), "PNG"));
  EXPECT_TRUE(contains(error_of(test::png_header_only(100000, 100000)), "exceeds the limit"));
  test::TiffSpec tiff{.width = 100000, .height = 100000, .pixels = "\x01\x02"};
  EXPECT_TRUE(contains(error_of(test::make_tiff(tiff)), "exceeds the limit"));
  EXPECT_TRUE(contains(error_of("P5\n10000 10000\n255\n\x01"), "truncated"));
  EXPECT_TRUE(contains(error_of("P5\n99999999999 1\n255\n\x01"), "width"));
  EXPECT_TRUE(contains(error_of("P5\n0 1\n255\n"), "empty"));
  EXPECT_TRUE(contains(error_of("P5\n1 1\n70000\n\x01\x02"), "maxval"));
  // The limit is an option: a real 64 x 64 image is refused under 100 pixels.
  const std::string png = as_string(encode_png(gradient(64, 64, 1, PixelType::UInt8)));
  EXPECT_TRUE(contains(error_of(png, 100), "exceeds the limit of 100 pixels"));
  EXPECT_THROW(parse_image(span_of(png), "x.png", {.max_pixels = 0}), InvalidArgument);
}

TEST(ImageBadInput, UnsupportedTiffLayoutsNameWhatIsWrong) {
  test::TiffSpec palette{.bits = 8, .photometric = 3, .colormap = true, .pixels = "abcd"};
  EXPECT_TRUE(contains(error_of(test::make_tiff(palette)), "palette"));
  test::TiffSpec twelve{.bits = 12, .pixels = "abcdef"};
  EXPECT_TRUE(contains(error_of(test::make_tiff(twelve)), "12-bit"));
  test::TiffSpec bilevel{.bits = 1, .pixels = "ab"};
  EXPECT_TRUE(contains(error_of(test::make_tiff(bilevel)), "1-bit"));
  test::TiffSpec signed16{.sample_format = 2, .pixels = "abcdefgh"};
  EXPECT_TRUE(contains(error_of(test::make_tiff(signed16)), "signed"));
  test::TiffSpec cmyk{.bits = 8, .samples = 4, .photometric = 5, .pixels = std::string(16, 'x')};
  EXPECT_TRUE(contains(error_of(test::make_tiff(cmyk)), "photometric"));
  test::TiffSpec short_strip{.pixels = "ab"};  // 2 of the 8 bytes a 2x2 16-bit strip needs
  EXPECT_TRUE(contains(error_of(test::make_tiff(short_strip)), "TIFF"));
}

TEST(ImageBadInput, MissingFileNamesIt) {
  try {
    read_image("/nonexistent/depth.png");
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/depth.png");
  }
}
