// `cloudforge rgbd DEPTH OUT --intrinsics FILE [--colour IMAGE]` as a user runs it: a synthetic
// 16-bit depth image of a plane comes out as its organized cloud, and the PCL grabber frames
// (with CLOUDFORGE_DATA) as the PCDs beside them, bit for bit.
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "cli/cli_runner.hpp"
#include "cloudforge/io/image/image_io.hpp"
#include "cloudforge/io/io.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

using test::run_cli;

TEST(CliRgbd, APlaneAtOneMetreComesOutOnItsPixelRays) {
  test::TempDir dir;
  Image depth = Image::make(64, 48, 1, PixelType::UInt16);
  auto* d = reinterpret_cast<std::uint16_t*>(depth.data.data());
  for (std::size_t i = 0; i < 64 * 48; ++i) d[i] = i % 64 == 5 ? 0 : 1000;  // column 5: no depth
  write_image(dir.file("d.png"), depth);
  test::write_bytes(dir.file("k.xml"),
                    "<depth><focal_length_x>50</focal_length_x><focal_length_y>50"
                    "</focal_length_y><principal_point_x>32</principal_point_x>"
                    "<principal_point_y>24</principal_point_y></depth>");
  auto r = run_cli("rgbd " + dir.file("d.png") + " " + dir.file("c.pcd") + " --intrinsics " +
                   dir.file("k.xml"));
  ASSERT_EQ(r.code, 0) << r.err;
  const PointCloud c = read_point_cloud(dir.file("c.pcd"));
  ASSERT_EQ(c.width, 64u);
  ASSERT_EQ(c.height, 48u);
  for (std::uint32_t v = 0; v < 48; ++v) {
    for (std::uint32_t u = 0; u < 64; ++u) {
      const Eigen::Vector3f& p = c.points[v * 64 + u];
      if (u == 5) {
        EXPECT_FALSE(p.allFinite());
        continue;
      }
      EXPECT_FLOAT_EQ(p.z(), 1.0f);
      EXPECT_NEAR(p.x(), (float(u) - 32) / 50, 1e-6);
      EXPECT_NEAR(p.y(), (float(v) - 24) / 50, 1e-6);
    }
  }
  r = run_cli("rgbd " + dir.file("d.png") + " " + dir.file("x.pcd") + " --intrinsics " +
              dir.file("k.xml") + " --depth-scale -1");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--depth-scale"), std::string::npos) << r.err;
  // A depth scale that makes every depth invalid is said, not silent.
  r = run_cli("rgbd " + dir.file("d.png") + " " + dir.file("n.pcd") + " --intrinsics " +
              dir.file("k.xml") + " --depth-scale 1e308");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("no pixel has a valid depth"), std::string::npos) << r.err;
  r = run_cli("rgbd " + dir.file("d.png") + " " + dir.file("x.pcd") + " --intrinsics " +
              dir.file("none.xml"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("none.xml"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.pcd")));
}

TEST(CliRgbd, TheGrabberFramesComeOutAsTheirPcds) {
  CLOUDFORGE_REQUIRE_DATA(xml, "rgbd/intrinsics.xml");
  const std::filesystem::path folder = std::filesystem::path(xml).parent_path();
  test::TempDir dir;
  for (const char* frame : {"frame_20121214T142255.814212", "frame_20121214T142256.332395"}) {
    const std::string base = (folder / frame).string();
    const auto r = run_cli("rgbd " + base + "_depth.tiff " + dir.file("f.pcd") + " --colour " +
                           base + "_rgb.tiff --intrinsics " + xml);
    ASSERT_EQ(r.code, 0) << r.err;
    const PointCloud got = read_point_cloud(dir.file("f.pcd"));
    const PointCloud want = read_point_cloud(base + ".pcd");
    ASSERT_EQ(got.size(), want.size());
    ASSERT_EQ(got.width, want.width);
    std::size_t differ = 0;
    for (std::size_t i = 0; i < got.size(); ++i) {
      const bool a = got.points[i].allFinite(), b = want.points[i].allFinite();
      if (a != b || (a && (got.points[i] != want.points[i] || got.colors[i] != want.colors[i]))) {
        ++differ;
      }
    }
    EXPECT_EQ(differ, 0u) << frame;
  }
}

// A frame written as float EXR depth (writers.depth_image) reads back as the same cloud.
TEST(CliRgbd, ExrDepthRoundTrips) {
  CLOUDFORGE_REQUIRE_DATA(xml, "rgbd/intrinsics.xml");
  const std::string depth =
      (std::filesystem::path(xml).parent_path() / "frame_20121214T142255.814212_depth.tiff")
          .string();
  test::TempDir dir;
  test::write_bytes(dir.file("p.json"), R"({"pipeline": [{"type": "readers.rgbd", "filename": ")" +
                                            depth + R"(", "intrinsics": ")" + xml +
                                            R"("}, {"type": "writers.depth_image", "filename": ")" +
                                            dir.file("d.exr") + R"("}]})");
  auto r = run_cli("run " + dir.file("p.json") + " -q");
  ASSERT_EQ(r.code, 0) << r.err;
  r = run_cli("rgbd " + dir.file("d.exr") + " " + dir.file("e.pcd") + " --intrinsics " + xml);
  ASSERT_EQ(r.code, 0) << r.err;
  r = run_cli("rgbd " + depth + " " + dir.file("t.pcd") + " --intrinsics " + xml);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(
      read_point_cloud(dir.file("e.pcd")).identical_to(read_point_cloud(dir.file("t.pcd"))));
}

}  // namespace
}  // namespace cloudforge
