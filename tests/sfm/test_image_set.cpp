// Image folders: which files are photographs, K.txt, EXIF focal lengths (written here with
// exiv2), COLMAP's default, camera grouping, downscaling maths and loading.
#include <cmath>
#include <filesystem>

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"  // exiv2 0.27's std::auto_ptr
#endif
#include <exiv2/exiv2.hpp>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/image/image_io.hpp"
#include "cloudforge/sfm/image_set.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

namespace {

// A w x h RGB image: a horizontal ramp in red, constant green 100.
Image ramp(std::uint32_t w, std::uint32_t h) {
  Image im = Image::make(w, h, 3, PixelType::UInt8);
  for (std::uint32_t y = 0; y < h; ++y) {
    for (std::uint32_t x = 0; x < w; ++x) {
      im.at<std::uint8_t>(x, y, 0) = static_cast<std::uint8_t>(x * 255 / (w - 1));
      im.at<std::uint8_t>(x, y, 1) = 100;
    }
  }
  return im;
}

void write_jpeg(const std::string& path, std::uint32_t w, std::uint32_t h) {
  const std::vector<std::byte> bytes = encode_jpeg(ramp(w, h));
  test::write_bytes(path, std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

// Sets EXIF fields on an existing file with exiv2.
void set_exif(const std::string& path, const std::string& make, double f35, double focal_mm,
              double plane_res_per_cm, std::uint16_t pixel_x) {
  Exiv2::Image::AutoPtr image = Exiv2::ImageFactory::open(path);
  image->readMetadata();
  Exiv2::ExifData& exif = image->exifData();
  exif["Exif.Image.Make"] = make;
  exif["Exif.Image.Model"] = "Model " + make;
  if (f35 > 0) exif["Exif.Photo.FocalLengthIn35mmFilm"] = static_cast<std::uint16_t>(f35);
  if (focal_mm > 0) {
    exif["Exif.Photo.FocalLength"] =
        Exiv2::URational(static_cast<std::uint32_t>(focal_mm * 10), 10);
  }
  if (plane_res_per_cm > 0) {
    exif["Exif.Photo.FocalPlaneXResolution"] =
        Exiv2::URational(static_cast<std::uint32_t>(plane_res_per_cm), 1);
    exif["Exif.Photo.FocalPlaneResolutionUnit"] = static_cast<std::uint16_t>(3);  // centimetre
  }
  if (pixel_x > 0) exif["Exif.Photo.PixelXDimension"] = pixel_x;
  image->writeMetadata();
}

}  // namespace

TEST(SfmImageSet, KFileParsesAndRefusesMalformedOnes) {
  test::TempDir dir;
  test::write_bytes(dir.file("K.txt"), "2759.48 0 1520.69 \n0 2764.16 1006.81 \n0 0 1");
  const Eigen::Matrix3d k = read_k_file(dir.file("K.txt"));
  EXPECT_EQ(k(0, 0), 2759.48);
  EXPECT_EQ(k(1, 1), 2764.16);
  EXPECT_EQ(k(0, 2), 1520.69);
  EXPECT_EQ(k(1, 2), 1006.81);
  const auto error_of = [&](const std::string& text) -> std::string {
    test::write_bytes(dir.file("bad.txt"), text);
    try {
      read_k_file(dir.file("bad.txt"));
    } catch (const IoError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error_of("1 0 1\n0 1 1\n0 0").find("9 numbers), found 8"), std::string::npos);
  EXPECT_NE(error_of("1 0 1\n0 x 1\n0 0 1").find("bad.txt:2: expected a number, got 'x'"),
            std::string::npos);
  EXPECT_NE(error_of("1 0 1\n0 1 1\n0 0 1 5").find("bad.txt:3: more than 9"), std::string::npos);
  EXPECT_NE(error_of("1 0 1\n0 1 1\n0 0 2").find("not a camera matrix"), std::string::npos);
  EXPECT_NE(error_of("-1 0 1\n0 1 1\n0 0 1").find("positive"), std::string::npos);
  EXPECT_NE(error_of("1 0.5 1\n0 1 1\n0 0 1").find("skewed"), std::string::npos);
  EXPECT_THROW(read_k_file(dir.file("none.txt")), IoError);
}

TEST(SfmImageSet, DownscaleMathsKeepsColmapsPixelCentres) {
  std::uint32_t w = 0, h = 0;
  scaled_size(3072, 2048, 1600, w, h);
  EXPECT_EQ(w, 1600u);
  EXPECT_EQ(h, 1066u);  // 2048 * 1600 / 3072 = 1066.67, truncated as COLMAP
  scaled_size(2048, 3072, 1600, w, h);
  EXPECT_EQ(w, 1066u);
  EXPECT_EQ(h, 1600u);
  scaled_size(3072, 2048, 3200, w, h);
  EXPECT_EQ(w, 3072u);
  scaled_size(3072, 2048, 0, w, h);
  EXPECT_EQ(h, 2048u);
  // A 2x downscale: pixel centre (0.5, 0.5) of the small image covers full-size pixels 0..1,
  // whose centres average to (1, 1): continuous coordinates simply halve, as do f and c.
  const SfmCamera full{CameraModel::Pinhole, 640, 480, {1000, 1010, 320.5, 240.25}};
  const SfmCamera half = scale_camera(full, 320, 240);
  EXPECT_EQ(half.params, (std::vector<double>{500, 505, 160.25, 120.125}));
  const SfmCamera simple{CameraModel::SimpleRadial, 3072, 2048, {2000, 1536, 1024, 0.1}};
  const SfmCamera s = scale_camera(simple, 1600, 1066);
  EXPECT_DOUBLE_EQ(s.params[0], 2000 * (1600.0 / 3072 + 1066.0 / 2048) / 2);
  EXPECT_DOUBLE_EQ(s.params[1], 1536 * 1600.0 / 3072);
  EXPECT_DOUBLE_EQ(s.params[2], 1024 * 1066.0 / 2048);
  EXPECT_EQ(s.params[3], 0.1);  // distortion is in normalised coordinates
}

TEST(SfmImageSet, ExifDefaultsAndCameraGroups) {
  test::TempDir dir;
  write_jpeg(dir.file("a.jpg"), 64, 48);
  set_exif(dir.file("a.jpg"), "Alpha", 50, 0, 0, 0);
  write_jpeg(dir.file("b.jpg"), 64, 48);
  set_exif(dir.file("b.jpg"), "Beta", 0, 4, 160, 128);  // 16 px/mm at 128 wide, stored 64 wide
  const std::vector<std::byte> png = encode_png(ramp(40, 30));
  test::write_bytes(dir.file("c.png"),
                    std::string(reinterpret_cast<const char*>(png.data()), png.size()));
  write_jpeg(dir.file("d.jpg"), 64, 48);
  set_exif(dir.file("d.jpg"), "Alpha", 50, 0, 0, 0);
  test::write_bytes(dir.file("notes.txt"), "not an image");
  std::filesystem::create_directory(dir.path() / "sub");

  const ImageSet set = scan_image_folder(dir.path().string());
  ASSERT_EQ(set.images.size(), 4u);
  EXPECT_EQ(set.images[0].name, "a.jpg");
  EXPECT_EQ(set.images[2].name, "c.png");
  EXPECT_EQ(set.images[2].format, ImageFormat::Png);
  EXPECT_EQ(set.images[0].make, "Alpha");
  EXPECT_EQ(set.images[0].model, "Model Alpha");
  ASSERT_EQ(set.cameras.size(), 3u);
  EXPECT_EQ(set.images[0].camera, set.images[3].camera);
  EXPECT_EQ(set.images[0].focal_source, FocalSource::Exif35mm);
  EXPECT_EQ(set.images[1].focal_source, FocalSource::ExifFocalPlane);
  EXPECT_EQ(set.images[2].focal_source, FocalSource::Default);
  const SfmCamera& ca = set.cameras[set.images[0].camera];
  EXPECT_EQ(ca.model, CameraModel::SimpleRadial);
  EXPECT_DOUBLE_EQ(ca.params[0], 50.0 / 36 * 64);
  EXPECT_EQ(ca.params[1], 32);
  EXPECT_EQ(ca.params[2], 24);
  EXPECT_DOUBLE_EQ(set.cameras[set.images[1].camera].params[0], 4 * 16.0 * 64 / 128);
  EXPECT_DOUBLE_EQ(set.cameras[set.images[2].camera].params[0], 1.2 * 40);
  EXPECT_EQ(set.cameras[set.images[2].camera].width, 40u);
  bool noted_txt = false, warned_default = false;
  for (const std::string& n : set.notes) {
    noted_txt |= n.rfind("notes.txt: skipped", 0) == 0;
    warned_default |= n.find("warning: 1 image(s) without a usable EXIF") != std::string::npos;
  }
  EXPECT_TRUE(noted_txt);
  EXPECT_TRUE(warned_default);
  EXPECT_EQ(test::invalid_option_of(
                [&] { scan_image_folder(dir.path().string(), {.single_camera = true}); }),
            "single_camera");
}

TEST(SfmImageSet, KFileAppliesToItsSizeAndSingleCameraShares) {
  test::TempDir dir;
  for (const char* n : {"0.jpg", "1.jpg", "2.jpg"}) write_jpeg(dir.file(n), 64, 48);
  set_exif(dir.file("1.jpg"), "Other", 28, 0, 0, 0);
  test::write_bytes(dir.file("K.txt"), "70 0 31.5\n0 71 23.5\n0 0 1\n");
  const ImageSet set = scan_image_folder(dir.path().string(), {.max_image_size = 32});
  ASSERT_EQ(set.cameras.size(), 1u);  // K.txt wins over EXIF
  EXPECT_EQ(set.cameras[0].model, CameraModel::Pinhole);
  EXPECT_EQ(set.cameras[0].params, (std::vector<double>{35, 35.5, 15.75, 11.75}));
  EXPECT_EQ(set.cameras[0].width, 32u);
  EXPECT_EQ(set.images[1].focal_source, FocalSource::KFile);
  EXPECT_EQ(set.images[1].scaled_height, 24u);
  const ImageSet no_k = scan_image_folder(dir.path().string(), {.k_file = "none"});
  EXPECT_EQ(no_k.cameras.size(), 2u);  // defaulted 0 and 2, EXIF 1
  EXPECT_EQ(no_k.images[0].camera, no_k.images[2].camera);
  const ImageSet single =
      scan_image_folder(dir.path().string(), {.k_file = "none", .single_camera = true});
  EXPECT_EQ(single.cameras.size(), 1u);
}

TEST(SfmImageSet, UnreadableImagesFailOrAreSkipped) {
  test::TempDir dir;
  write_jpeg(dir.file("good.jpg"), 32, 32);
  test::write_bytes(dir.file("broken.jpg"), std::string("\xff\xd8\xff\xe0garbage", 11));
  try {
    scan_image_folder(dir.path().string());
    ADD_FAILURE() << "no error";
  } catch (const IoError& e) {
    EXPECT_EQ(e.file(), dir.file("broken.jpg"));
  }
  const ImageSet set = scan_image_folder(dir.path().string(), {.skip_unreadable = true});
  ASSERT_EQ(set.images.size(), 1u);
  ASSERT_FALSE(set.notes.empty());
  EXPECT_EQ(set.notes[0].rfind("broken.jpg: skipped", 0), 0u);
  test::TempDir empty;
  EXPECT_THROW(scan_image_folder(empty.path().string()), IoError);
  EXPECT_THROW(scan_image_folder(empty.file("missing")), IoError);
}

TEST(SfmImageSet, LoadsGreyAndRgbAtTheScaledSize) {
  test::TempDir dir;
  const std::vector<std::byte> png = encode_png(ramp(64, 48));
  test::write_bytes(dir.file("r.png"),
                    std::string(reinterpret_cast<const char*>(png.data()), png.size()));
  const ImageSet set = scan_image_folder(dir.path().string(), {.max_image_size = 32});
  const Image grey = load_sfm_image(set, 0);
  ASSERT_EQ(grey.width, 32u);
  ASSERT_EQ(grey.height, 24u);
  EXPECT_EQ(grey.channels, 1u);
  const Image rgb = load_sfm_image(set, 0, SfmImageColor::Rgb);
  EXPECT_EQ(rgb.channels, 3u);
  // Area averaging: small pixel x covers full pixels 2x and 2x + 1.
  for (std::uint32_t x = 0; x < 32; ++x) {
    const double red = ((2 * x) * 255 / 63 + (2 * x + 1) * 255 / 63) / 2.0;
    EXPECT_NEAR(rgb.at<std::uint8_t>(x, 5, 0), red, 1.0);
    EXPECT_EQ(rgb.at<std::uint8_t>(x, 5, 1), 100);
    EXPECT_NEAR(grey.at<std::uint8_t>(x, 5), 0.299 * red + 0.587 * 100, 1.0);
  }
  EXPECT_EQ(test::invalid_option_of([&] { load_sfm_image(set, 1); }), "index");
}

TEST(SfmImageSet, HerzJesuUsesItsKFile) {
  CLOUDFORGE_REQUIRE_DATA(k_file, "images/herzjesu-p8/images/K.txt");
  const std::string folder = std::filesystem::path(k_file).parent_path().string();
  const ImageSet set = scan_image_folder(folder);
  ASSERT_EQ(set.images.size(), 8u);
  ASSERT_EQ(set.cameras.size(), 1u);
  EXPECT_EQ(set.cameras[0].params, (std::vector<double>{2759.48, 2764.16, 1520.69, 1006.81}));
  EXPECT_EQ(set.images[7].name, "0007.jpg");
  EXPECT_EQ(set.images[0].width, 3072u);
  const ImageSet small = scan_image_folder(folder, {.max_image_size = 1600});
  EXPECT_EQ(small.cameras[0].width, 1600u);
  EXPECT_EQ(small.cameras[0].height, 1066u);
  EXPECT_DOUBLE_EQ(small.cameras[0].params[0], 2759.48 * 1600 / 3072);
  EXPECT_DOUBLE_EQ(small.cameras[0].params[3], 1006.81 * 1066 / 2048);
  const ImageSet exif = scan_image_folder(folder, {.k_file = "none"});
  EXPECT_NE(exif.images[0].focal_source, FocalSource::KFile);
  EXPECT_GT(exif.cameras[0].params[0], 0);
}

#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif
