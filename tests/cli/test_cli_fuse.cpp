// `cloudforge fuse OUT --depth PATTERN --intrinsics FILE [--colour PATTERN] [--poses FILE]` as a
// user runs it: the PCL grabber frames tracked and fused into one coloured mesh, the same frames
// at given poses, and each kind of bad call refused with one clear error and no output.
#include <filesystem>

#include <gtest/gtest.h>

#include "cli/cli_runner.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/io/poses.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

using test::run_cli;

struct GrabberFiles {
  std::string depth, colour, intrinsics;
};

std::string fuse_call(const GrabberFiles& g, const std::string& out) {
  return "fuse " + out + " --depth '" + g.depth + "' --colour '" + g.colour + "' --intrinsics " +
         g.intrinsics;
}

TEST(CliFuse, GrabberFramesTrackedIntoOneColouredMesh) {
  CLOUDFORGE_REQUIRE_DATA(intrinsics, "rgbd/intrinsics.xml");
  const std::string folder = std::filesystem::path(intrinsics).parent_path().string();
  const GrabberFiles g{folder + "/*_depth.tiff", folder + "/*_rgb.tiff", intrinsics};
  test::TempDir dir;
  auto r = run_cli(fuse_call(g, dir.file("m.ply")) + " --trajectory-out " + dir.file("t.txt"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("3 of 3 frames fused"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("triangles"), std::string::npos) << r.out;
  const TriangleMesh mesh = read_mesh(dir.file("m.ply"));
  EXPECT_GT(mesh.triangles.size(), 100000u);
  EXPECT_EQ(mesh.vertex_colors.size(), mesh.vertices.size());
  const std::vector<ScanPose> trajectory = read_pose_text(dir.file("t.txt"));
  ASSERT_EQ(trajectory.size(), 3u);
  EXPECT_TRUE(trajectory[0].pose.matrix().isIdentity(0));
  // The hand-held camera moved about a centimetre over the three frames.
  const double moved = trajectory[2].pose.translation().norm();
  EXPECT_GT(moved, 0.002);
  EXPECT_LT(moved, 0.05);
  // The same frames at the poses tracked: the same mesh, also with the named poses reversed.
  r = run_cli(fuse_call(g, dir.file("p.ply")) + " --poses " + dir.file("t.txt"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(read_mesh(dir.file("p.ply")).identical_to(mesh));
  write_pose_text(dir.file("reversed.txt"),
                  std::vector<ScanPose>(trajectory.rbegin(), trajectory.rend()));
  r = run_cli(fuse_call(g, dir.file("r.ply")) + " --poses " + dir.file("reversed.txt"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(read_mesh(dir.file("r.ply")).identical_to(mesh));
  // Far from the origin float vertices lose precision: said.
  std::vector<ScanPose> far = trajectory;
  for (ScanPose& p : far) p.pose.translation().x() += 1e6;
  write_pose_text(dir.file("far.txt"), far);
  r = run_cli(fuse_call(g, dir.file("f.ply")) + " --poses " + dir.file("far.txt"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("from the origin"), std::string::npos) << r.err;
}

TEST(CliFuse, AtlasTextureWrittenBesideTheObjAndIntoTheGlb) {
  CLOUDFORGE_REQUIRE_DATA(intrinsics, "rgbd/intrinsics.xml");
  const std::string folder = std::filesystem::path(intrinsics).parent_path().string();
  const GrabberFiles g{folder + "/*_depth.tiff", folder + "/*_rgb.tiff", intrinsics};
  test::TempDir dir;
  auto r = run_cli(fuse_call(g, dir.file("m.obj")) + " --texture atlas");
  ASSERT_EQ(r.code, 0) << r.err;
  const TriangleMesh obj = read_mesh(dir.file("m.obj"));
  EXPECT_EQ(obj.triangle_uvs.size(), 3 * obj.triangles.size());
  EXPECT_NE(test::read_bytes(dir.file("m.mtl")).find("map_Kd m.png"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir.file("m.png")));
  r = run_cli(fuse_call(g, dir.file("m.glb")) + " --texture atlas");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GT(std::filesystem::file_size(dir.file("m.glb")),
            std::filesystem::file_size(dir.file("m.png")));
  // PLY has no place for the image: said, and the mesh still written with its UVs.
  r = run_cli(fuse_call(g, dir.file("m.ply")) + " --texture atlas");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("cannot hold a texture"), std::string::npos) << r.err;
  // Vertex colours from the frames: every vertex coloured.
  r = run_cli(fuse_call(g, dir.file("v.ply")) + " --texture vertex_colors");
  ASSERT_EQ(r.code, 0) << r.err;
  const TriangleMesh coloured = read_mesh(dir.file("v.ply"));
  EXPECT_EQ(coloured.vertex_colors.size(), coloured.vertices.size());
}

// The shipped pipeline on the grabber frames: a textured OBJ and GLB and the trajectory.
TEST(CliFuse, ShippedPipelineFusesAndTexturesTheGrabberFrames) {
  CLOUDFORGE_REQUIRE_DATA(intrinsics, "rgbd/intrinsics.xml");
  const std::string data = std::filesystem::path(intrinsics).parent_path().parent_path().string();
  test::TempDir dir;
  const auto r = run_cli("run pipelines/rgbd_to_mesh.json --var data=" + data +
                             " --var out=" + dir.path().string() + " -q",
                         "cd " + std::string(CLOUDFORGE_FIXTURES_DIR) + "/../.. && ");
  ASSERT_EQ(r.code, 0) << r.err;
  const TriangleMesh obj = read_mesh(dir.file("room.obj"));
  EXPECT_GT(obj.triangles.size(), 300000u);  // 5 mm voxels over a room corner
  EXPECT_EQ(obj.triangle_uvs.size(), 3 * obj.triangles.size());
  EXPECT_TRUE(std::filesystem::exists(dir.file("room.png")));
  EXPECT_EQ(read_mesh(dir.file("room.glb")).triangles.size(), obj.triangles.size());
  EXPECT_EQ(read_pose_text(dir.file("trajectory.txt")).size(), 3u);
}

// Files the fusion writes besides OUT (the trajectory, an OBJ's texture sidecars) may not
// replace its inputs or a read-only file.
TEST(CliFuse, NoOutputReplacesAnInput) {
  CLOUDFORGE_REQUIRE_DATA(intrinsics, "rgbd/intrinsics.xml");
  const std::string folder = std::filesystem::path(intrinsics).parent_path().string();
  test::TempDir dir;
  const std::string depth = dir.file("a_depth.tiff");
  std::filesystem::copy_file(folder + "/frame_20121214T142255.814212_depth.tiff", depth);
  std::filesystem::copy_file(folder + "/frame_20121214T142255.814212_rgb.tiff", dir.file("a.png"));
  const std::string before = test::read_bytes(depth);
  const std::string call = "fuse " + dir.file("m.ply") + " --depth '" + dir.file("*_depth.tiff") +
                           "' --intrinsics " + intrinsics;
  auto r = run_cli(call + " --trajectory-out " + depth);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("is also the input"), std::string::npos) << r.err;
  EXPECT_EQ(test::read_bytes(depth), before);
  test::write_bytes(dir.file("ro.txt"), "keep");
  std::filesystem::permissions(dir.file("ro.txt"), std::filesystem::perms::owner_read);
  r = run_cli(call + " --trajectory-out " + dir.file("ro.txt"));
  EXPECT_EQ(r.code, 1) << r.err;  // by its mode bits, so also as root
  EXPECT_NE(r.err.find("read-only"), std::string::npos) << r.err;
  EXPECT_EQ(test::read_bytes(dir.file("ro.txt")), "keep");
  // a.obj's texture would be a.png, a colour input.
  r = run_cli("fuse " + dir.file("a.obj") + " --depth '" + dir.file("*_depth.tiff") +
              "' --colour '" + dir.file("*.png") + "' --intrinsics " + intrinsics +
              " --texture atlas");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("would hold the OBJ's texture"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("a.obj")));
}

TEST(CliFuse, BadCallsAreRefusedWithNoOutput) {
  CLOUDFORGE_REQUIRE_DATA(intrinsics, "rgbd/intrinsics.xml");
  const std::string folder = std::filesystem::path(intrinsics).parent_path().string();
  const GrabberFiles g{folder + "/*_depth.tiff", folder + "/*_rgb.tiff", intrinsics};
  test::TempDir dir;
  const std::string out = dir.file("m.ply");
  struct Case {
    std::string call;
    int code;
    std::string says;
  };
  test::write_bytes(dir.file("two.txt"),
                    "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n"
                    "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  const std::vector<Case> cases{
      {"fuse " + out + " --depth '" + folder + "/*_none.png' --intrinsics " + intrinsics, 1,
       "no file matches"},
      {"fuse " + out + " --depth '" + g.depth + "' --colour '" + folder + "/*.pcd' --intrinsics " +
           intrinsics,
       1, ".pcd"},
      {fuse_call(g, out) + " --poses " + dir.file("two.txt"), 1, "2 poses for the 3 frames"},
      {fuse_call(g, out) + " --voxel 0", 2, "--voxel"},
      {fuse_call(g, out) + " --voxel 0.02 --trunc 0.01", 2, "--trunc"},
      {fuse_call(g, out) + " --tracking sideways", 2, "--tracking"},
      {"fuse " + out + " --depth '" + g.depth + "' --intrinsics " + intrinsics +
           " --photometric-weight 0.1",
       2, "needs --colour"},
      {fuse_call({g.depth, g.colour, dir.file("none.xml")}, out), 1, "none.xml"},
      {"fuse " + out + " --depth '" + g.depth + "' --intrinsics " + intrinsics + " --texture atlas",
       2, "--texture"},
  };
  for (const Case& c : cases) {
    const auto r = run_cli(c.call);
    EXPECT_EQ(r.code, c.code) << c.call << "\n" << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.call << "\n" << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.call;
  }
}

}  // namespace
}  // namespace cloudforge
