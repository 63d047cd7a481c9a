// Frame files fused at their poses: the same volume as integrating the images directly, and one
// clear error naming the file for each kind of bad frame.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/image/image_io.hpp"
#include "cloudforge/rgbd/fusion.hpp"
#include "io/image_test_files.hpp"
#include "rgbd/sphere_scene.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;
using namespace cloudforge::test;

namespace {

struct SphereFrames {
  TempDir dir;
  std::vector<RgbdFrameFiles> frames;
  std::vector<Eigen::Isometry3d> poses;
  RgbdCalibration calibration;
};

// The sphere's float depth renders (TIFF keeps float32 exactly) and flat colour images on disk.
SphereFrames write_sphere_frames() {
  SphereFrames s;
  s.calibration.depth = camera_intrinsics();
  s.poses = views_around();
  const Image colour = flat_colour(s.calibration.depth);
  for (std::size_t i = 0; i < s.poses.size(); ++i) {
    const std::string stem = s.dir.file("view_" + std::to_string(100 + i));
    write_image(stem + "_depth.tiff", render_sphere(s.calibration.depth, s.poses[i]));
    write_image(stem + "_rgb.png", colour);
    s.frames.push_back({stem + "_depth.tiff", stem + "_rgb.png"});
  }
  return s;
}

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(RgbdFusion, FilesFuseToTheVolumeOfTheImagesThemselves) {
  const SphereFrames s = write_sphere_frames();
  const RgbdFusion fused = fuse_rgbd_frames(s.frames, s.calibration, s.poses, sphere_options());
  ASSERT_EQ(fused.frames.size(), s.frames.size());
  for (const RgbdFrameReport& f : fused.frames) EXPECT_GT(f.valid_pixels, 1000u);
  const TriangleMesh want = fused_sphere(sphere_options()).extract_mesh();
  EXPECT_TRUE(fused.volume.extract_mesh().identical_to(want));
}

TEST(RgbdFusion, WithoutColourFilesTheVolumeKeepsNoColour) {
  SphereFrames s = write_sphere_frames();
  for (RgbdFrameFiles& f : s.frames) f.colour.clear();
  const RgbdFusion fused = fuse_rgbd_frames(s.frames, s.calibration, s.poses, sphere_options());
  EXPECT_FALSE(fused.volume.options().with_color);
  EXPECT_TRUE(fused.volume.extract_mesh().vertex_colors.empty());
}

TEST(RgbdFusion, FramesPairByPositionAndCountsMustAgree) {
  const auto frames = pair_rgbd_frames({"a_d.png", "b_d.png"}, {"a_c.png", "b_c.png"});
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[1].depth, "b_d.png");
  EXPECT_EQ(frames[1].colour, "b_c.png");
  EXPECT_EQ(pair_rgbd_frames({"a_d.png"}, {})[0].colour, "");
  const std::string e = error_of([] { pair_rgbd_frames({"a_d.png", "b_d.png"}, {"a_c.png"}); });
  EXPECT_NE(e.find("b_d.png"), std::string::npos) << e;
}

TEST(RgbdFusion, BadFramesNameTheirFile) {
  SphereFrames s = write_sphere_frames();
  const TsdfOptions o = sphere_options();
  // A colour image of another size.
  write_image(s.dir.file("small.png"), flat_colour({.width = 20, .height = 10}));
  auto frames = s.frames;
  frames[3].colour = s.dir.file("small.png");
  std::string e = error_of([&] { fuse_rgbd_frames(frames, s.calibration, s.poses, o); });
  EXPECT_NE(e.find("small.png"), std::string::npos) << e;
  // A corrupt depth file.
  frames = s.frames;
  write_bytes(s.dir.file("broken.tiff"), "II*\0garbage");
  frames[2].depth = s.dir.file("broken.tiff");
  e = error_of([&] { fuse_rgbd_frames(frames, s.calibration, s.poses, o); });
  EXPECT_NE(e.find("broken.tiff"), std::string::npos) << e;
  // A colour image given as depth (three channels).
  frames = s.frames;
  frames[1].depth = s.frames[1].colour;
  e = error_of([&] { fuse_rgbd_frames(frames, s.calibration, s.poses, o); });
  EXPECT_NE(e.find(s.frames[1].colour), std::string::npos) << e;
  // 16-bit depth after float frames.
  Image units =
      Image::make(camera_intrinsics().width, camera_intrinsics().height, 1, PixelType::UInt16);
  write_image(s.dir.file("units.png"), units);
  frames = s.frames;
  frames[4].depth = s.dir.file("units.png");
  e = error_of([&] { fuse_rgbd_frames(frames, s.calibration, s.poses, o); });
  EXPECT_NE(e.find("units.png"), std::string::npos) << e;
  // A depth image of another size than the calibration's.
  frames = s.frames;
  write_image(s.dir.file("wide.tiff"), Image::make(50, 40, 1, PixelType::Float32));
  frames[0].depth = s.dir.file("wide.tiff");
  e = error_of([&] { fuse_rgbd_frames(frames, s.calibration, s.poses, o); });
  EXPECT_NE(e.find("wide.tiff"), std::string::npos) << e;
}

TEST(RgbdFusion, PosesMustBeOnePerFrameAndRigid) {
  const SphereFrames s = write_sphere_frames();
  const TsdfOptions o = sphere_options();
  std::vector<Eigen::Isometry3d> poses(s.poses.begin(), s.poses.end() - 1);
  EXPECT_THROW(fuse_rgbd_frames(s.frames, s.calibration, poses, o), InvalidArgument);
  poses = s.poses;
  poses[2].matrix()(0, 0) = 2;  // a scale
  try {
    fuse_rgbd_frames(s.frames, s.calibration, poses, o);
    ADD_FAILURE();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.option(), "poses");
  }
}

TEST(RgbdFusion, AFrameBeyondTheFrameLimitIsRefusedBeforeDecoding) {
  SphereFrames s = write_sphere_frames();
  // 8192 x 8192 = 2^26 pixels: an image io would read (as a texture), not an RGB-D frame.
  write_bytes(s.dir.file("huge.png"), png_header_only(8192, 8192));
  s.frames[1].depth = s.dir.file("huge.png");
  const std::string e =
      error_of([&] { fuse_rgbd_frames(s.frames, s.calibration, s.poses, sphere_options()); });
  EXPECT_NE(e.find("huge.png"), std::string::npos) << e;
  EXPECT_NE(e.find("exceeds the limit"), std::string::npos) << e;
}
