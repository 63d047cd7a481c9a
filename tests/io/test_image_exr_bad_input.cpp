// Truncated, corrupt and hostile EXR files: one IoError naming the file, and no allocation that
// the file's size does not justify (the header scan refuses before OpenEXR sizes anything).
#include <gtest/gtest.h>

#include <cstring>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/image/image_io.hpp"
#include "io/exr_test_files.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

namespace {

std::string as_string(const std::vector<std::byte>& bytes) {
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

std::span<const std::byte> span_of(const std::string& s) {
  return std::as_bytes(std::span(s.data(), s.size()));
}

std::string error_of(const std::string& bytes, std::uint64_t max_pixels = kDefaultMaxImagePixels) {
  try {
    parse_image(span_of(bytes), "bad.exr", {.max_pixels = max_pixels});
  } catch (const IoError& e) {
    EXPECT_EQ(e.file(), "bad.exr");
    return e.what();
  }
  ADD_FAILURE() << "no IoError for " << bytes.size() << " bytes";
  return {};
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

Image depth(std::uint32_t w, std::uint32_t h) {
  Image image = Image::make(w, h, 1, PixelType::Float32);
  for (std::uint32_t y = 0; y < h; ++y) {
    for (std::uint32_t x = 0; x < w; ++x) image.at<float>(x, y) = 0.5f + 0.01f * float(x * y);
  }
  return image;
}

// `exr` with the box2i value of attribute `attribute` replaced by the given window.
std::string with_window(std::string exr, const std::string& attribute, std::int32_t min_x,
                        std::int32_t min_y, std::int32_t max_x, std::int32_t max_y) {
  const std::string key = attribute + std::string("\0box2i\0", 7);
  const std::size_t at = exr.find(key);
  EXPECT_NE(at, std::string::npos);
  const std::int32_t box[] = {min_x, min_y, max_x, max_y};  // little-endian, as EXR stores it
  std::memcpy(exr.data() + at + key.size() + 4, box, sizeof box);
  return exr;
}

std::string tiled_file(int tile) {
  test::TempDir dir;
  test::write_exr(dir.file("t.exr"), {.width = 40,
                                      .height = 30,
                                      .tile_w = tile,
                                      .tile_h = tile,
                                      .channels = {{"Z", Imf::HALF, std::vector<float>(1200, 1)}}});
  return test::read_bytes(dir.file("t.exr"));
}

}  // namespace

TEST(ImageExrBadInput, EveryTruncationIsOneIoError) {
  const std::pair<const char*, std::string> files[] = {
      {"scanline zip", as_string(encode_exr(depth(33, 40)))}, {"tiled", tiled_file(16)}};
  for (const auto& [layout, bytes] : files) {
    SCOPED_TRACE(layout);
    const Image whole = parse_image(span_of(bytes), "whole");
    for (std::size_t cut = 1; cut < bytes.size(); cut += 1 + bytes.size() / 150) {
      try {
        EXPECT_TRUE(parse_image(span_of(bytes.substr(0, cut)), "bad.exr").data == whole.data)
            << "cut at " << cut;
      } catch (const IoError& e) {
        EXPECT_EQ(e.file(), "bad.exr");
        EXPECT_TRUE(contains(e.what(), "EXR")) << e.what();
      }
    }
    EXPECT_TRUE(contains(error_of(bytes.substr(0, bytes.size() - 5)), "EXR"));
  }
}

TEST(ImageExrBadInput, CorruptBytesGiveAnErrorOrAnImageNeverACrash) {
  const std::string good = as_string(encode_exr(depth(50, 50)));
  std::size_t errors = 0;
  for (std::size_t at = 8; at < good.size(); at += 7) {
    std::string bad = good;
    bad[at] = static_cast<char>(bad[at] ^ 0xa5);
    try {
      parse_image(span_of(bad), "bad.exr");
    } catch (const IoError& e) {
      EXPECT_EQ(e.file(), "bad.exr");
      ++errors;
    }
  }
  EXPECT_GT(errors, 0u);  // the flips in headers and zlib streams are caught
}

TEST(ImageExrBadInput, HugeWindowsAreRefusedBeforeAllocating) {
  const std::string exr = as_string(encode_exr(depth(8, 8)));
  // 100000 x 100000 pixels: above the default limit, refused by size.
  std::string huge = with_window(with_window(exr, "dataWindow", 0, 0, 99999, 99999),
                                 "displayWindow", 0, 0, 99999, 99999);
  EXPECT_TRUE(contains(error_of(huge), "100000 x 100000 exceeds the limit")) << error_of(huge);
  // 2^32 wide (int32 extremes), and inverted windows.
  EXPECT_TRUE(contains(error_of(with_window(exr, "dataWindow", INT32_MIN, 0, INT32_MAX, 0)),
                       "exceeds the limit"));
  EXPECT_TRUE(contains(error_of(with_window(exr, "dataWindow", 5, 0, 4, 7)), "inverted"));
  EXPECT_TRUE(contains(error_of(with_window(exr, "displayWindow", 0, 9, 7, -9)), "inverted"));
  // 16384 x 16384 fits the limit, but its 1024 chunk offsets cannot fit this small file.
  std::string big = with_window(with_window(exr, "dataWindow", 0, 0, 16383, 16383), "displayWindow",
                                0, 0, 16383, 16383);
  EXPECT_TRUE(contains(error_of(big), "more chunks than the file holds"));
  // A display window beyond the limit while the data window is small.
  EXPECT_TRUE(contains(error_of(with_window(exr, "displayWindow", 0, 0, 99999, 99999)),
                       "exceeds the limit"));
  // The limit is an option.
  EXPECT_TRUE(contains(error_of(exr, 63), "exceeds the limit of 63 pixels"));
}

TEST(ImageExrBadInput, HostileHeaderFieldsAreRefused) {
  const std::string exr = as_string(encode_exr(depth(8, 8)));
  // An attribute announcing 2 GB.
  std::string big_attribute = exr;
  const std::string key = std::string("compression\0compression\0", 24);
  const std::size_t at = big_attribute.find(key);
  ASSERT_NE(at, std::string::npos);
  std::memcpy(big_attribute.data() + at + key.size(), "\xff\xff\xff\x7f", 4);
  EXPECT_TRUE(contains(error_of(big_attribute), "does not fit the file"));
  // Deep data, an unknown version, a header cut before its end.
  std::string deep = exr;
  deep[5] = static_cast<char>(deep[5] | 0x08);
  EXPECT_TRUE(contains(error_of(deep), "deep"));
  std::string version = exr;
  version[4] = 3;
  EXPECT_TRUE(contains(error_of(version), "version 3"));
  EXPECT_TRUE(contains(error_of(exr.substr(0, 12)), "truncated header"));
  EXPECT_TRUE(contains(error_of(exr.substr(0, 30)), "'channels' of 19 bytes does not fit"));
  EXPECT_TRUE(contains(error_of(std::string("\x76\x2f\x31\x01", 4)), "truncated"));
  // Tiles far larger than the image.
  std::string tiled = tiled_file(16);
  const std::string tiles = std::string("tiles\0tiledesc\0", 15);
  const std::size_t t = tiled.find(tiles);
  ASSERT_NE(t, std::string::npos);
  std::memcpy(tiled.data() + t + tiles.size() + 4, "\x00\x00\x01\x00\x00\x00\x01\x00", 8);
  EXPECT_TRUE(contains(error_of(tiled), "tile size 65536 x 65536"));
}

TEST(ImageExrBadInput, SubsampledChannelsAreRefused) {
  test::TempDir dir;
  Imf::Header header(4, 4);
  header.channels().insert("Z", Imf::Channel(Imf::FLOAT, 2, 2));
  std::vector<float> z(4, 1.f);
  Imf::FrameBuffer frame;
  frame.insert("Z", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(z.data()), 4, 8, 2, 2));
  {
    Imf::OutputFile file(dir.file("s.exr").c_str(), header);
    file.setFrameBuffer(frame);
    file.writePixels(4);
  }
  EXPECT_TRUE(contains(error_of(test::read_bytes(dir.file("s.exr"))), "subsampled"));
}
