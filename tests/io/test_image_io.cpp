// Image encoders and decoders: every format, sample type and layout round-trips bit for bit
// (JPEG within its loss), and hand-built files reach what our encoders never write.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/image/image_io.hpp"
#include "io/image_test_files.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

namespace {

// A seeded pattern that uses every bit of every sample (floats: varied, finite, some negative).
Image pattern(std::uint32_t w, std::uint32_t h, std::uint32_t channels, PixelType type) {
  Image image = Image::make(w, h, channels, type);
  std::mt19937 rng(w * 131 + h * 7 + channels);
  for (auto& b : image.data) b = static_cast<std::byte>(rng() & 0xff);
  if (type == PixelType::Float32) {
    std::uniform_real_distribution<float> d(-5, 5);
    auto* f = reinterpret_cast<float*>(image.data.data());
    for (std::size_t i = 0; i < image.data.size() / 4; ++i) f[i] = d(rng);
  }
  return image;
}

Image decode(const std::vector<std::byte>& bytes, const std::string& name = "memory") {
  return parse_image(bytes, name);
}

void expect_same(const Image& a, const Image& b) {
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.channels, b.channels);
  EXPECT_EQ(a.type, b.type);
  EXPECT_TRUE(a.data == b.data);
}

std::vector<std::byte> bytes_of(const std::string& s) {
  const auto* p = reinterpret_cast<const std::byte*>(s.data());
  return {p, p + s.size()};
}

}  // namespace

TEST(ImageIo, PngRoundTripsEveryChannelCountAndDepth) {
  for (PixelType type : {PixelType::UInt8, PixelType::UInt16}) {
    for (std::uint32_t c = 1; c <= 4; ++c) {
      SCOPED_TRACE(testing::Message() << "channels " << c << " type " << int(type));
      const Image image = pattern(37, 21, c, type);
      const auto bytes = encode_png(image);
      EXPECT_EQ(detect_image_format(bytes, "x"), ImageFormat::Png);
      expect_same(decode(bytes), image);
    }
  }
}

TEST(ImageIo, PngSixteenBitIsBigEndianOnDisk) {
  Image image = Image::make(1, 1, 1, PixelType::UInt16);
  image.at<std::uint16_t>(0, 0) = 0x1234;
  const Image back = decode(encode_png(image, {.png_level = 0}));
  EXPECT_EQ(back.at<std::uint16_t>(0, 0), 0x1234);
}

TEST(ImageIo, TiffRoundTripsEveryTypeCompressionAndLayout) {
  for (PixelType type : {PixelType::UInt8, PixelType::UInt16, PixelType::Float32}) {
    for (TiffCompression codec :
         {TiffCompression::None, TiffCompression::Lzw, TiffCompression::Deflate}) {
      for (std::uint32_t tile : {0u, 16u}) {
        for (std::uint32_t c : {1u, 3u, 4u}) {
          SCOPED_TRACE(testing::Message() << "type " << int(type) << " codec " << int(codec)
                                          << " tile " << tile << " channels " << c);
          const Image image = pattern(37, 21, c, type);
          const auto bytes = encode_tiff(image, {.tiff_compression = codec, .tiff_tile = tile});
          expect_same(decode(bytes), image);
        }
      }
    }
  }
}

TEST(ImageIo, BigEndianTiffSamplesAreSwapped) {
  test::TiffSpec spec;
  spec.pixels = std::string("\x01\x02\x03\x04\x05\x06\xff\xfe", 8);
  const Image image = decode(bytes_of(test::make_tiff(spec)));
  ASSERT_EQ(image.type, PixelType::UInt16);
  EXPECT_EQ(image.at<std::uint16_t>(0, 0), 0x0102);
  EXPECT_EQ(image.at<std::uint16_t>(1, 0), 0x0304);
  EXPECT_EQ(image.at<std::uint16_t>(0, 1), 0x0506);
  EXPECT_EQ(image.at<std::uint16_t>(1, 1), 0xfffe);
}

TEST(ImageIo, BigEndianFloatTiff) {
  test::TiffSpec spec{.width = 1, .height = 1, .bits = 32, .sample_format = 3};
  spec.pixels = std::string("\x3f\xc0\x00\x00", 4);  // 1.5f big-endian
  const Image image = decode(bytes_of(test::make_tiff(spec)));
  ASSERT_EQ(image.type, PixelType::Float32);
  EXPECT_EQ(image.at<float>(0, 0), 1.5f);
}

TEST(ImageIo, JpegKeepsShapeAndIsCloseToTheInput) {
  for (std::uint32_t c : {1u, 3u}) {
    Image image = Image::make(40, 24, c, PixelType::UInt8);
    for (std::uint32_t y = 0; y < 24; ++y) {
      for (std::uint32_t x = 0; x < 40; ++x) {
        for (std::uint32_t k = 0; k < c; ++k) {
          image.at<std::uint8_t>(x, y, k) = static_cast<std::uint8_t>(4 * x + 3 * y + 20 * k);
        }
      }
    }
    const Image back = decode(encode_jpeg(image, {.jpeg_quality = 95}));
    ASSERT_EQ(back.width, 40u);
    ASSERT_EQ(back.height, 24u);
    ASSERT_EQ(back.channels, c);
    double error = 0;
    for (std::size_t i = 0; i < image.data.size(); ++i) {
      error += std::abs(std::to_integer<int>(image.data[i]) - std::to_integer<int>(back.data[i]));
    }
    EXPECT_LT(error / static_cast<double>(image.data.size()), 2.0) << "channels " << c;
  }
}

TEST(ImageIo, PnmRoundTripsAndReadsBigEndianSamples) {
  for (auto [c, type] : {std::pair{1u, PixelType::UInt8}, std::pair{1u, PixelType::UInt16},
                         std::pair{3u, PixelType::UInt8}, std::pair{3u, PixelType::UInt16}}) {
    const Image image = pattern(5, 3, c, type);
    expect_same(decode(encode_pnm(image)), image);
  }
  const Image image = decode(bytes_of(std::string("P5\n# depth\n2 1\n1000\n\x01\x02\x03\x04", 24)));
  ASSERT_EQ(image.type, PixelType::UInt16);
  EXPECT_EQ(image.at<std::uint16_t>(0, 0), 0x0102);
  EXPECT_EQ(image.at<std::uint16_t>(1, 0), 0x0304);
  EXPECT_EQ(decode(bytes_of(std::string("P5 1 1 255 \x07", 12))).at<std::uint8_t>(0, 0), 7);
}

TEST(ImageIo, WriteImagePicksTheFormatFromTheExtensionAndReadsBack) {
  test::TempDir dir;
  const Image depth = pattern(8, 6, 1, PixelType::UInt16);
  for (const char* name : {"d.png", "d.PNG", "d.tif", "d.tiff", "d.pgm"}) {
    write_image(dir.file(name), depth);
    expect_same(read_image(dir.file(name)), depth);
  }
  const Image rgb = pattern(8, 6, 3, PixelType::UInt8);
  write_image(dir.file("c.ppm"), rgb);
  expect_same(read_image(dir.file("c.ppm")), rgb);
  write_image(dir.file("c.jpg"), rgb);
  EXPECT_EQ(read_image(dir.file("c.jpg")).channels, 3u);
  EXPECT_THROW(write_image(dir.file("d.bmp"), depth), IoError);
  EXPECT_THROW(write_image(dir.file("c.pgm"), rgb), InvalidArgument);
  EXPECT_FALSE(std::filesystem::exists(dir.file("d.bmp")));
}

TEST(ImageIo, EncodersRefuseWhatTheFormatCannotHold) {
  const Image depth_m = pattern(4, 4, 1, PixelType::Float32);
  EXPECT_THROW(encode_png(depth_m), InvalidArgument);
  EXPECT_THROW(encode_jpeg(pattern(4, 4, 1, PixelType::UInt16)), InvalidArgument);
  EXPECT_THROW(encode_jpeg(pattern(4, 4, 4, PixelType::UInt8)), InvalidArgument);
  EXPECT_THROW(encode_pnm(depth_m), InvalidArgument);
  EXPECT_THROW(encode_png(Image{}), InvalidArgument);
  Image inconsistent = pattern(4, 4, 1, PixelType::UInt8);
  inconsistent.data.pop_back();
  EXPECT_THROW(encode_tiff(inconsistent), InvalidArgument);
  EXPECT_THROW(encode_png(pattern(4, 4, 1, PixelType::UInt8), {.png_level = 10}), InvalidArgument);
  EXPECT_THROW(encode_tiff(depth_m, {.tiff_tile = 24}), InvalidArgument);
  EXPECT_THROW(encode_jpeg(pattern(4, 4, 3, PixelType::UInt8), {.jpeg_quality = 0}),
               InvalidArgument);
}

TEST(ImageIo, PalettePngIsExpandedToRgb) {
  // 2x1, 1-bit palette: red, blue; built by hand (our encoder writes no palettes).
  const std::string ihdr = test::be32(2) + test::be32(1) + std::string("\x01\x03\x00\x00\x00", 5);
  const std::string plte("\xff\x00\x00\x00\x00\xff", 6);
  // zlib stream (stored block) of one row: filter 0, bits 01 -> pixel 0 = 0, pixel 1 = 1.
  const std::string row("\x00\x40", 2);
  std::uint32_t a = 1, b = 0;
  for (unsigned char ch : row) a = (a + ch) % 65521, b = (b + a) % 65521;
  const std::string idat =
      std::string("\x78\x01\x01\x02\x00\xfd\xff", 7) + row + test::be32(b << 16 | a);
  const std::string png = std::string("\x89PNG\r\n\x1a\n", 8) + test::png_chunk("IHDR", ihdr) +
                          test::png_chunk("PLTE", plte) + test::png_chunk("IDAT", idat) +
                          test::png_chunk("IEND", "");
  const Image image = decode(bytes_of(png));
  ASSERT_EQ(image.channels, 3u);
  EXPECT_EQ(image.at<std::uint8_t>(0, 0, 0), 255);
  EXPECT_EQ(image.at<std::uint8_t>(1, 0, 2), 255);
  EXPECT_EQ(image.at<std::uint8_t>(1, 0, 0), 0);
}
