// OpenEXR: float depth round-trips bit for bit (NaN, 0, infinities kept), files written with
// OpenEXR's own API (HALF, UINT, tiled, mipmapped, every compression, offset windows, layers)
// read as documented, and an EXR depth gives the cloud a float TIFF of it gives.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#include <ImfInputFile.h>
#include "cloudforge/core/error.hpp"
#include "cloudforge/io/image/image_io.hpp"
#include "cloudforge/rgbd/rgbd_to_cloud.hpp"
#include "io/exr_test_files.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

namespace {

// A depth frame in metres with every special value a sensor or renderer writes: 0 (no return),
// NaN (two payloads), +-inf, -0, a denormal, and seeded depths between 0.3 and 6 m.
Image special_depth(std::uint32_t w, std::uint32_t h) {
  Image depth = Image::make(w, h, 1, PixelType::Float32);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> d(0.3f, 6.f);
  for (std::uint32_t y = 0; y < h; ++y) {
    for (std::uint32_t x = 0; x < w; ++x) depth.at<float>(x, y) = d(rng);
  }
  const float specials[] = {0.f,
                            std::numeric_limits<float>::quiet_NaN(),
                            std::bit_cast<float>(0x7fc01234u),
                            std::numeric_limits<float>::infinity(),
                            -std::numeric_limits<float>::infinity(),
                            -0.f,
                            std::numeric_limits<float>::denorm_min()};
  for (std::size_t i = 0; i < std::size(specials); ++i) {
    depth.at<float>(static_cast<std::uint32_t>(i * 3 % w), static_cast<std::uint32_t>(i % h)) =
        specials[i];
  }
  return depth;
}

std::vector<float> ramp(std::size_t n, float start, float step) {
  std::vector<float> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = start + step * static_cast<float>(i);
  return v;
}

Image read_spec(const test::ExrSpec& spec) {
  test::TempDir dir;
  const std::string path = dir.file("spec.exr");
  test::write_exr(path, spec);
  return read_image(path);
}

std::vector<float> floats(const Image& image) {
  std::vector<float> out(image.data.size() / 4);
  std::memcpy(out.data(), image.data.data(), image.data.size());
  return out;
}

}  // namespace

TEST(ImageExr, FloatDepthRoundTripsBitForBit) {
  test::TempDir dir;
  const Image depth = special_depth(37, 23);
  write_image(dir.file("d.exr"), depth);
  const Image back = read_image(dir.file("d.exr"));
  EXPECT_EQ(back.width, 37u);
  EXPECT_EQ(back.height, 23u);
  EXPECT_EQ(back.channels, 1u);
  EXPECT_EQ(back.type, PixelType::Float32);
  EXPECT_TRUE(back.data == depth.data);  // bytes: NaN payloads and -0 included
  const std::vector<std::byte> bytes = encode_exr(depth);
  EXPECT_EQ(detect_image_format(bytes, "m"), ImageFormat::Exr);
  // Also from memory, and the file is what the header promises: one FLOAT channel Z, ZIP.
  EXPECT_TRUE(parse_image(bytes, "m").data == depth.data);
  Imf::InputFile file(dir.file("d.exr").c_str());
  EXPECT_EQ(file.header().compression(), Imf::ZIP_COMPRESSION);
  ASSERT_NE(file.header().channels().findChannel("Z"), nullptr);
  EXPECT_EQ(file.header().channels().findChannel("Z")->type, Imf::FLOAT);
}

TEST(ImageExr, RgbAndRgbaFloatRoundTrip) {
  for (std::uint32_t channels : {3u, 4u}) {
    Image image = Image::make(9, 5, channels, PixelType::Float32);
    const std::vector<float> v = ramp(9 * 5 * channels, -2.f, 0.137f);
    std::memcpy(image.data.data(), v.data(), image.data.size());
    const std::vector<std::byte> bytes = encode_exr(image);
    const Image back = parse_image(bytes, "rgb.exr");
    EXPECT_EQ(back.channels, channels);
    EXPECT_TRUE(back.data == image.data);
  }
}

TEST(ImageExr, EncoderRefusesWhatExrDoesNotHold) {
  test::TempDir dir;
  EXPECT_THROW(write_image(dir.file("d.exr"), Image::make(4, 4, 1, PixelType::UInt16)),
               InvalidArgument);
  EXPECT_THROW(encode_exr(Image::make(4, 4, 2, PixelType::Float32)), InvalidArgument);
  EXPECT_THROW(encode_exr(Image{}), InvalidArgument);
  EXPECT_FALSE(std::filesystem::exists(dir.file("d.exr")));
}

TEST(ImageExr, HalfDepthIsWidenedExactly) {
  const std::vector<float> v = ramp(8 * 6, 0.25f, 0.0733f);
  const Image image = read_spec({.channels = {{"Z", Imf::HALF, v}}});
  ASSERT_EQ(image.type, PixelType::Float32);
  const std::vector<float> got = floats(image);
  for (std::size_t i = 0; i < v.size(); ++i) {
    EXPECT_EQ(got[i], static_cast<float>(half(v[i]))) << i;  // half's own value, exactly
    EXPECT_NEAR(got[i], v[i], v[i] * 1e-3);
  }
}

TEST(ImageExr, UintChannelIsReadAsFloat) {
  const std::vector<float> v = {0, 1, 2, 3, 65536, 16777216, 7, 8, 9, 10, 11, 12};
  const Image image = read_spec({.width = 4, .height = 3, .channels = {{"id", Imf::UINT, v}}});
  EXPECT_EQ(floats(image), v);
}

TEST(ImageExr, TiledAndMipmappedFilesReadTheirFullResolution) {
  const std::vector<float> v = ramp(37 * 21, 0.5f, 0.001f);
  for (auto levels : {Imf::ONE_LEVEL, Imf::MIPMAP_LEVELS, Imf::RIPMAP_LEVELS}) {
    SCOPED_TRACE(levels);
    const Image image = read_spec({.width = 37,
                                   .height = 21,
                                   .compression = Imf::PIZ_COMPRESSION,
                                   .tile_w = 16,
                                   .tile_h = 8,
                                   .levels = levels,
                                   .channels = {{"Z", Imf::FLOAT, v}}});
    EXPECT_EQ(image.width, 37u);
    EXPECT_EQ(floats(image), v);
  }
}

TEST(ImageExr, EveryCompressionReads) {
  const std::vector<float> v = ramp(40 * 33, 0.5f, 0.002f);
  using C = Imf::Compression;
  for (C c : {C::NO_COMPRESSION, C::RLE_COMPRESSION, C::ZIPS_COMPRESSION, C::ZIP_COMPRESSION,
              C::PIZ_COMPRESSION, C::PXR24_COMPRESSION, C::B44_COMPRESSION, C::B44A_COMPRESSION,
              C::DWAA_COMPRESSION, C::DWAB_COMPRESSION}) {
    SCOPED_TRACE(static_cast<int>(c));
    for (auto type : {Imf::HALF, Imf::FLOAT}) {
      const Image image =
          read_spec({.width = 40, .height = 33, .compression = c, .channels = {{"Z", type, v}}});
      const std::vector<float> got = floats(image);
      // Lossless for FLOAT but PXR24 (24-bit floats); B44 and DWA are lossy for HALF only.
      const bool lossy = (c == C::PXR24_COMPRESSION && type == Imf::FLOAT) ||
                         (type == Imf::HALF && c >= C::B44_COMPRESSION);
      for (std::size_t i = 0; i < v.size(); ++i) {
        const float expected = type == Imf::HALF ? static_cast<float>(half(v[i])) : v[i];
        if (lossy) {
          ASSERT_NEAR(got[i], expected, 0.02f * expected) << i;
        } else {
          ASSERT_EQ(got[i], expected) << i;
        }
      }
    }
  }
}

TEST(ImageExr, ChannelChoiceFollowsTheDocumentedOrder) {
  const std::vector<float> a = ramp(48, 1, 1), b = ramp(48, 100, 1), c = ramp(48, 200, 1),
                           z = ramp(48, 300, 1);
  // Depth wins over colour; layer names as Blender writes them.
  Image image = read_spec({.channels = {{"R", Imf::FLOAT, a},
                                        {"G", Imf::FLOAT, b},
                                        {"B", Imf::FLOAT, c},
                                        {"Z", Imf::FLOAT, z}}});
  EXPECT_EQ(floats(image), z);
  image = read_spec({.channels = {{"ViewLayer.Combined.R", Imf::FLOAT, a},
                                  {"ViewLayer.Depth.Z", Imf::FLOAT, z}}});
  EXPECT_EQ(floats(image), z);
  // RGB in R, G, B order whatever the file's (alphabetical) order, A last.
  image = read_spec({.channels = {{"B", Imf::FLOAT, c},
                                  {"A", Imf::FLOAT, z},
                                  {"G", Imf::FLOAT, b},
                                  {"R", Imf::FLOAT, a}}});
  ASSERT_EQ(image.channels, 4u);
  EXPECT_EQ(image.at<float>(2, 1, 0), a[10]);
  EXPECT_EQ(image.at<float>(2, 1, 1), b[10]);
  EXPECT_EQ(image.at<float>(2, 1, 2), c[10]);
  EXPECT_EQ(image.at<float>(2, 1, 3), z[10]);
  EXPECT_EQ(floats(read_spec({.channels = {{"Y", Imf::HALF, a}}})), a);
  EXPECT_EQ(floats(read_spec({.channels = {{"R", Imf::FLOAT, b}}})), b);
  EXPECT_EQ(floats(read_spec({.channels = {{"distance", Imf::FLOAT, c}}})), c);
  try {
    read_spec({.channels = {{"u", Imf::FLOAT, a}, {"v", Imf::FLOAT, b}}});
    FAIL() << "two unknown channels read";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("u, v"), std::string::npos) << e.what();
  }
}

TEST(ImageExr, DataWindowIsPlacedInTheDisplayWindow) {
  // A 4 x 3 crop at (2, 3) of a 10 x 8 frame: pixels keep their frame coordinates, the rest is 0.
  const std::vector<float> v = ramp(12, 1, 1);
  Image image = read_spec({.width = 4,
                           .height = 3,
                           .data_x = 2,
                           .data_y = 3,
                           .display_w = 10,
                           .display_h = 8,
                           .channels = {{"Z", Imf::FLOAT, v}}});
  ASSERT_EQ(image.width, 10u);
  ASSERT_EQ(image.height, 8u);
  for (std::uint32_t y = 0; y < 8; ++y) {
    for (std::uint32_t x = 0; x < 10; ++x) {
      const bool in = x >= 2 && x < 6 && y >= 3 && y < 6;
      EXPECT_EQ(image.at<float>(x, y), in ? v[(y - 3) * 4 + (x - 2)] : 0.f) << x << "," << y;
    }
  }
  // Overscan: a 6 x 5 window at (-1, -2) over a 3 x 2 frame keeps the frame's part.
  const std::vector<float> w = ramp(30, 1, 1);
  image = read_spec({.width = 6,
                     .height = 5,
                     .data_x = -1,
                     .data_y = -2,
                     .display_w = 3,
                     .display_h = 2,
                     .channels = {{"Z", Imf::FLOAT, w}}});
  ASSERT_EQ(image.width, 3u);
  for (std::uint32_t y = 0; y < 2; ++y) {
    for (std::uint32_t x = 0; x < 3; ++x) EXPECT_EQ(image.at<float>(x, y), w[(y + 2) * 6 + x + 1]);
  }
}

TEST(ImageExr, DepthGivesTheCloudOfTheSameFloatTiff) {
  test::TempDir dir;
  const Image depth = special_depth(64, 48);
  write_image(dir.file("d.exr"), depth);
  write_image(dir.file("d.tiff"), depth);
  const PinholeIntrinsics k{.width = 64, .height = 48, .fx = 60, .fy = 61, .cx = 31.5, .cy = 23};
  const PointCloud from_exr = rgbd_to_cloud(read_image(dir.file("d.exr")), nullptr, k);
  const PointCloud from_tiff = rgbd_to_cloud(read_image(dir.file("d.tiff")), nullptr, k);
  ASSERT_EQ(from_exr.size(), 64u * 48u);
  ASSERT_EQ(from_exr.size(), from_tiff.size());
  EXPECT_EQ(std::memcmp(from_exr.points.data(), from_tiff.points.data(),
                        from_exr.size() * sizeof(Eigen::Vector3f)),
            0);
  // And it is a real cloud: a finite point at a valid pixel, NaN at the 0 and NaN pixels.
  EXPECT_TRUE(from_exr.points[5 * 64 + 10].allFinite());
  EXPECT_TRUE(std::isnan(from_exr.points[0].z()));
  EXPECT_TRUE(std::isnan(from_exr.points[1 * 64 + 3].z()));
}
