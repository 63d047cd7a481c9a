// COLMAP's text model: exact round trips, COLMAP's own layout and IDs, and every malformed-file
// error naming its file and line.
#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/ply/ply.hpp"
#include "cloudforge/sfm/colmap_text.hpp"
#include "colmap_text_fuzz_input.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

namespace {

// Two cameras, three registered images with keypoints, points with tracks of 2-3 views.
SfmReconstruction random_model(std::uint32_t seed, bool with_unregistered = false) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-10, 10);
  SfmReconstruction r;
  r.cameras.push_back(
      {CameraModel::SimpleRadial, 3072, 2048, {2759.48 + u(rng) / 7, 1536, 1024, -0.0123}});
  r.cameras.push_back(
      {CameraModel::OpenCV, 640, 480, {500.1, 499.9, 320.5, 240.25, 0.1, -0.01, 1e-4, -2e-5}});
  const std::size_t n_images = with_unregistered ? 4 : 3;
  for (std::size_t i = 0; i < n_images; ++i) {
    SfmImage im;
    im.name = "img_" + std::to_string(i) + ".jpg";
    im.camera = static_cast<std::uint32_t>(i % 2);
    im.registered = !(with_unregistered && i == 1);
    im.pose.rotation =
        Eigen::Quaterniond(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng))).normalized();
    im.pose.translation = {u(rng), u(rng), u(rng) * 1e-7};
    for (int k = 0; k < 20; ++k) im.points.push_back({u(rng) * 100 + 1000, u(rng) * 50 + 500});
    im.point3d.assign(im.points.size(), kInvalidId);
    r.images.push_back(im);
  }
  std::vector<std::uint32_t> reg;
  for (std::uint32_t i = 0; i < n_images; ++i) {
    if (r.images[i].registered) reg.push_back(i);
  }
  for (std::uint32_t p = 0; p < 12; ++p) {
    SfmPoint pt;
    pt.position = {u(rng), u(rng), u(rng) + 1e-12};
    pt.color = {static_cast<std::uint8_t>(p * 20), 7, 255};
    pt.error = std::abs(u(rng)) / 3;
    const std::size_t views = p % 2 == 0 ? 2 : 3;
    for (std::size_t v = 0; v < views; ++v) {
      const std::uint32_t img = reg[(p + v) % reg.size()];
      pt.track.push_back({img, p});  // keypoint p of each image: never shared between points
      r.images[img].point3d[p] = p;
    }
    r.points.push_back(pt);
  }
  return r;
}

void expect_same(const SfmReconstruction& a, const SfmReconstruction& b) {
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  for (std::size_t c = 0; c < a.cameras.size(); ++c) {
    EXPECT_EQ(a.cameras[c].model, b.cameras[c].model);
    EXPECT_EQ(a.cameras[c].width, b.cameras[c].width);
    EXPECT_EQ(a.cameras[c].height, b.cameras[c].height);
    EXPECT_EQ(a.cameras[c].params, b.cameras[c].params);  // bit-exact
  }
  ASSERT_EQ(a.images.size(), b.images.size());
  for (std::size_t i = 0; i < a.images.size(); ++i) {
    EXPECT_EQ(a.images[i].name, b.images[i].name);
    EXPECT_EQ(a.images[i].camera, b.images[i].camera);
    EXPECT_EQ(a.images[i].registered, b.images[i].registered);
    EXPECT_EQ(a.images[i].pose.rotation.coeffs(), b.images[i].pose.rotation.coeffs());
    EXPECT_EQ(a.images[i].pose.translation, b.images[i].pose.translation);
    EXPECT_EQ(a.images[i].points, b.images[i].points);
    EXPECT_EQ(a.images[i].point3d, b.images[i].point3d);
  }
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t p = 0; p < a.points.size(); ++p) {
    EXPECT_EQ(a.points[p].position, b.points[p].position);
    EXPECT_EQ(a.points[p].color, b.points[p].color);
    EXPECT_EQ(a.points[p].error, b.points[p].error);
    ASSERT_EQ(a.points[p].track.size(), b.points[p].track.size());
    for (std::size_t t = 0; t < a.points[p].track.size(); ++t) {
      EXPECT_EQ(a.points[p].track[t].image, b.points[p].track[t].image);
      EXPECT_EQ(a.points[p].track[t].keypoint, b.points[p].track[t].keypoint);
    }
  }
}

// The IoError message `parse` gives for these three file contents ("" when none).
std::string error_of(const std::string& cams, const std::string& imgs, const std::string& pts) {
  try {
    parse_colmap_text(cams, imgs, pts);
  } catch (const IoError& e) {
    return e.what();
  }
  return "";
}

const std::string kCams = "# c\n1 PINHOLE 100 80 50 50 50 40\n";
const std::string kImgs =
    "1 1 0 0 0 0 0 0 1 a.jpg\n10 10 1 20 20 -1\n2 1 0 0 0 1 0 0 1 b.jpg\n30 30 1\n";
const std::string kPts = "1 0 0 5 10 20 30 0.5 1 0 2 0\n";

}  // namespace

TEST(SfmColmapText, RoundTripIsBitExact) {
  test::TempDir dir;
  const SfmReconstruction r = random_model(3);
  write_colmap_text(dir.path().string(), r);
  const ColmapTextModel back = read_colmap_text(dir.path().string());
  expect_same(r, back.reconstruction);
  EXPECT_EQ(back.camera_ids, (std::vector<std::uint32_t>{1, 2}));
  EXPECT_EQ(back.image_ids, (std::vector<std::uint32_t>{1, 2, 3}));
  ASSERT_EQ(back.point_ids.size(), 12u);
  EXPECT_EQ(back.point_ids.back(), 12u);
}

TEST(SfmColmapText, WritesColmapsLayout) {
  test::TempDir dir;
  SfmReconstruction r;
  r.cameras.push_back({CameraModel::SimpleRadial, 3072, 2048, {2559.68, 1536, 1024, -0.1}});
  SfmImage im;
  im.name = "0000.jpg";
  im.registered = true;
  im.pose.translation = {0.5, -1, 2};
  im.points = {{10.5, 20.25}, {1, 2}};
  r.images = {im, im};
  r.images[1].name = "0001.jpg";
  r.points.push_back({{1, 2, 3}, {255, 128, 0}, 0.25, {{0, 1}, {1, 1}}});
  write_colmap_text(dir.path().string(), r);
  EXPECT_EQ(test::read_bytes(dir.file("cameras.txt")),
            "# Camera list with one line of data per camera:\n"
            "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
            "# Number of cameras: 1\n"
            "1 SIMPLE_RADIAL 3072 2048 2559.6799999999998 1536 1024 -0.10000000000000001\n");
  EXPECT_EQ(test::read_bytes(dir.file("images.txt")),
            "# Image list with two lines of data per image:\n"
            "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
            "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
            "# Number of images: 2, mean observations per image: 1\n"
            "1 1 0 0 0 0.5 -1 2 1 0000.jpg\n"
            "10.5 20.25 -1 1 2 1\n"
            "2 1 0 0 0 0.5 -1 2 1 0001.jpg\n"
            "10.5 20.25 -1 1 2 1\n");
  EXPECT_EQ(test::read_bytes(dir.file("points3D.txt")),
            "# 3D point list with one line of data per point:\n"
            "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
            "# Number of points: 1, mean track length: 2\n"
            "1 1 2 3 255 128 0 0.25 1 1 2 1\n");
}

TEST(SfmColmapText, UnregisteredImagesAreLeftOut) {
  test::TempDir dir;
  const SfmReconstruction r = random_model(5, true);
  write_colmap_text(dir.path().string(), r);
  const ColmapTextModel back = read_colmap_text(dir.path().string());
  ASSERT_EQ(back.reconstruction.images.size(), 3u);
  EXPECT_EQ(back.image_ids, (std::vector<std::uint32_t>{1, 3, 4}));  // index + 1 of the written
  EXPECT_EQ(back.reconstruction.images[1].name, "img_2.jpg");
  // Tracks now index the read images: image 2 of the model is index 1 of the file's.
  for (std::size_t p = 0; p < r.points.size(); ++p) {
    for (std::size_t t = 0; t < r.points[p].track.size(); ++t) {
      const std::uint32_t written = r.points[p].track[t].image;
      EXPECT_EQ(back.image_ids[back.reconstruction.points[p].track[t].image], written + 1);
    }
  }
}

TEST(SfmColmapText, ReadsSparseIdsInAnyOrder) {
  const ColmapTextModel m = parse_colmap_text(
      "7 SIMPLE_PINHOLE 10 10 5 5 5\n3 PINHOLE 20 20 9 9 10 10\n",
      "# x\n\n42 1 0 0 0 0 0 0 3 far.png\n1 2 900 3 4 -1 5 6 900\n5 1 0 0 0 0 0 0 7 near.png\n\n",
      "900 1 1 1 0 0 0 0.1 42 0 42 2\n");
  EXPECT_EQ(m.camera_ids, (std::vector<std::uint32_t>{3, 7}));
  EXPECT_EQ(m.image_ids, (std::vector<std::uint32_t>{5, 42}));
  const SfmReconstruction& r = m.reconstruction;
  EXPECT_EQ(r.images[0].name, "near.png");
  EXPECT_EQ(r.images[0].camera, 1u);  // CAMERA_ID 7
  EXPECT_EQ(r.images[1].camera, 0u);  // CAMERA_ID 3
  EXPECT_TRUE(r.images[0].points.empty());
  ASSERT_EQ(r.images[1].point3d.size(), 3u);
  EXPECT_EQ(r.images[1].point3d[1], kInvalidId);
  EXPECT_EQ(r.images[1].point3d[2], 0u);
  ASSERT_EQ(r.points[0].track.size(), 2u);
  EXPECT_EQ(r.points[0].track[1].image, 1u);
  EXPECT_EQ(r.points[0].track[1].keypoint, 2u);
  EXPECT_TRUE(r.images[0].registered);
}

TEST(SfmColmapText, MalformedFilesNameFileLineAndProblem) {
  EXPECT_EQ(error_of(kCams, kImgs, kPts), "");
  const auto has = [](const std::string& message, const std::string& part) {
    EXPECT_NE(message.find(part), std::string::npos) << message << "\nlacks: " << part;
  };
  has(error_of("1 FISHEYE 10 10 1\n", "", ""), "cameras.txt:1: camera model 'FISHEYE'");
  has(error_of("1 PINHOLE 10 10 1 2 3\n", "", ""), "cameras.txt:1: PINHOLE takes 4 parameters");
  has(error_of("1 PINHOLE 10 0 1 2 3 4\n", "", ""), "cameras.txt:1: expected HEIGHT");
  has(error_of("1 PINHOLE 10 10 1 2 nan 4\n", "", ""), "expected a camera parameter");
  has(error_of("\n1 PINHOLE 10 10 1 2 3 4\n1 PINHOLE 10 10 1 2 3 4\n", "", ""),
      "cameras.txt:3: CAMERA_ID 1 again (first on line 2)");
  has(error_of("0 PINHOLE 10 10 1 2 3 4\n", "", ""), "expected CAMERA_ID");
  has(error_of(kCams, "1 1 0 0 0 0 0 0 2 a.jpg\n\n", ""), "images.txt:1: CAMERA_ID 2 is not in");
  has(error_of(kCams, "1 1 0 0 0 0 0 0 1 a.jpg\n", ""), "images.txt:1: image 1 has no POINTS2D");
  has(error_of(kCams, "1 1 0 0 0 0 0 0 1 a.jpg\n1 2\n", ""), "images.txt:2: POINTS2D needs 3");
  has(error_of(kCams, "1 1 0 0 0 0 0 0 1\n\n", ""), "images.txt:1: expected NAME");
  has(error_of(kCams, "1 0 0 0 0 0 0 0 1 a.jpg\n\n", ""), "far from unit length");
  has(error_of(kCams, "1 1 0 0 0 0 0 0 1 a.jpg\n1 2 5\n", ""),
      "images.txt:2: keypoint 0 names POINT3D_ID 5, not in");
  has(error_of(kCams, kImgs, "1 0 0 5 10 20 30 0.5 1 0 3 0\n"),
      "points3D.txt:1: the track names IMAGE_ID 3");
  has(error_of(kCams, kImgs, "1 0 0 5 10 20 30 0.5 1 0 2 1\n"),
      "points3D.txt:1: the track names POINT2D_IDX 1 of IMAGE_ID 2, which has 1");
  has(error_of(kCams, kImgs, "1 0 0 5 10 20 30 0.5 1 1 2 0\n"),
      "the track names keypoint 1 of IMAGE_ID 1, but images.txt:2 gives it POINT3D_ID -1");
  has(error_of(kCams, kImgs, "1 0 0 5 10 20 30 0.5 1\n"), "points3D.txt:1: TRACK needs 2 numbers");
  has(error_of(kCams, kImgs, "1 0 0 5 10 20 256 0.5 1 0 2 0\n"), "expected B");
  has(error_of(kCams, kImgs, "1 0 0 5 10 20\n"), "points3D.txt:1: expected B, the line ends");
  has(error_of(kCams, kImgs, "1 0 0 5 10 20 30 0.5 1 0 2 0 1 0\n"), "lists 3 elements but 2");
  has(error_of(kCams, kImgs, "1 0 0 5 10 20 30 0.5 1 0\n"), "lists 1 elements but 2");
  has(error_of(kCams, kImgs, "1 0 0 5 10 20 30 0.5 2 0\n"),
      "points3D.txt:1: the track of POINT3D_ID 1 lists 1");
  has(error_of(kCams, kImgs, "1 0 0 5 10 20 30 0.5 1 0 2 0\n1 0 0 0 0 0 0 0\n"),
      "points3D.txt:2: POINT3D_ID 1 again");
  // A missing folder names the file.
  try {
    read_colmap_text("/nonexistent/model");
    ADD_FAILURE() << "no error";
  } catch (const IoError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/model/cameras.txt");
  }
}

TEST(SfmColmapText, InconsistentModelsAreRefusedBeforeWriting) {
  test::TempDir dir;
  SfmReconstruction r = random_model(9);
  r.points[0].track.push_back(r.points[0].track[0]);
  EXPECT_EQ(test::invalid_option_of([&] { write_colmap_text(dir.path().string(), r); }),
            "reconstruction");
  r = random_model(9);
  r.images[0].name = "with space.jpg";
  EXPECT_EQ(test::invalid_option_of([&] { write_colmap_text(dir.path().string(), r); }),
            "reconstruction");
  r = random_model(9);
  r.cameras[0].params.pop_back();
  EXPECT_EQ(test::invalid_option_of([&] { write_colmap_text(dir.path().string(), r); }),
            "reconstruction");
  EXPECT_FALSE(std::filesystem::exists(dir.file("cameras.txt")));
}

TEST(SfmColmapText, SparsePlyHasPositionsAndColours) {
  test::TempDir dir;
  const SfmReconstruction r = random_model(11);
  write_sparse_ply(dir.file("sparse.ply"), r);
  const PointCloud c = read_ply_cloud(dir.file("sparse.ply"));
  ASSERT_EQ(c.points.size(), r.points.size());
  ASSERT_EQ(c.colors.size(), r.points.size());
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    EXPECT_EQ(c.points[i], r.points[i].position.cast<float>());
    EXPECT_EQ(c.colors[i], r.points[i].color);
  }
}

TEST(SfmColmapText, FuzzInputLayoutSplitsAtNulBytes) {
  const std::string input = kCams + std::string(1, '\0') + kImgs + std::string(1, '\0') + kPts;
  const ColmapTextModel m = parse_colmap_fuzz_input(input);
  EXPECT_EQ(m.reconstruction.points.size(), 1u);
  EXPECT_THROW(parse_colmap_fuzz_input(kCams + std::string(1, '\0') + "1 1 0 0 0 0 0 0 1 a\n"),
               IoError);
  // Fuzz findings, if any, replay here: each must parse or throw IoError.
  const std::filesystem::path dir =
      std::filesystem::path(CLOUDFORGE_FIXTURES_DIR) / "fuzz_regressions" / "colmap_text";
  if (!std::filesystem::exists(dir)) return;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    try {
      parse_colmap_fuzz_input(test::read_bytes(entry.path().string()));
    } catch (const IoError&) {
    }
  }
}
