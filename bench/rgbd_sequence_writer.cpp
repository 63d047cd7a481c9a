// The synthetic sequence of bench/compare_rgbd_trajectory.sh: MESH scaled x4 about its centre
// (the Stanford bunny at statue size, 60 cm), seen by FRAMES cameras on the tests' orbit (radius
// 1.2 m, 0.4 m up, tests/rgbd/trajectory_scene.hpp) with Kinect depth noise (seeded). Writes
// into OUTDIR:
//   frames/frame_NNN_depth.png, frame_NNN_rgb.png  16-bit millimetre depth, 8-bit RGB
//   intrinsics.json    Open3D's camera JSON: WIDTH x (WIDTH * 3 / 4), f = 525 * WIDTH / 640
//   gt_poses.txt       camera -> world per frame, 4x4 text blocks named by the depth file
//   gt_mesh.ply        the centred, scaled mesh (world coordinates)
//   gt_observed_frame0.ply  its faces some camera saw, in the first camera's coordinates (where
//                      a tracker that starts at identity builds its model)
// Prints "FRAMES WIDTH HEIGHT FOCAL DIAGONAL" (the mesh's bounding-box diagonal in metres).
//   rgbd_sequence_writer MESH OUTDIR FRAMES WIDTH SEED
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cloudforge/io/io.hpp"
#include "cloudforge/io/poses.hpp"
#include "cloudforge/rgbd/texture_projection.hpp"
#include "rgbd/trajectory_scene.hpp"

namespace {

using namespace cloudforge;

// Kinect's 640 x 480 intrinsics scaled to `width` (principal point at the image centre).
PinholeIntrinsics scaled_kinect(std::uint32_t width) {
  const double s = double(width) / 640.0;
  const std::uint32_t height = width * 3 / 4;
  return {.width = width,
          .height = height,
          .fx = 525.0 * s,
          .fy = 525.0 * s,
          .cx = 0.5 * double(width) - 0.5,
          .cy = 0.5 * double(height) - 0.5};
}

void write_open3d_intrinsics(const std::string& path, const PinholeIntrinsics& k) {
  std::ofstream out(path);
  // Column-major K, as Open3D writes it.
  out << "{\"width\": " << k.width << ", \"height\": " << k.height << ", \"intrinsic_matrix\": ["
      << k.fx << ", 0, 0, 0, " << k.fy << ", 0, " << k.cx << ", " << k.cy << ", 1]}\n";
}

// The faces some camera saw, moved by `to_frame0` (world -> first camera).
TriangleMesh observed_part(const TriangleMesh& mesh, const PinholeIntrinsics& k,
                           const std::vector<Eigen::Isometry3d>& poses,
                           const Eigen::Isometry3d& to_frame0) {
  std::vector<std::uint8_t> seen(mesh.triangles.size(), 0);
  for (const Eigen::Isometry3d& pose : poses) {
    const auto v = visible_faces(mesh, Camera{k, pose});
    for (std::size_t f = 0; f < seen.size(); ++f) seen[f] |= v[f];
  }
  TriangleMesh out = mesh;
  out.triangles.clear();
  for (std::size_t f = 0; f < seen.size(); ++f) {
    if (seen[f]) out.triangles.push_back(mesh.triangles[f]);
  }
  const Eigen::Isometry3f t = to_frame0.cast<float>();
  for (Eigen::Vector3f& v : out.vertices) v = t * v;
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: rgbd_sequence_writer MESH OUTDIR FRAMES WIDTH SEED\n");
    return 2;
  }
  const std::string out = argv[2];
  const auto frames = std::strtoull(argv[3], nullptr, 10);
  const auto width = static_cast<std::uint32_t>(std::strtoul(argv[4], nullptr, 10));
  const std::uint64_t seed = std::strtoull(argv[5], nullptr, 10);
  if (frames < 2 || width < 64 || width % 4 != 0) {
    std::fprintf(stderr, "rgbd_sequence_writer: FRAMES >= 2, WIDTH >= 64 and a multiple of 4\n");
    return 2;
  }
  std::filesystem::create_directories(out + "/frames");
  const TriangleMesh mesh = test::centred_and_scaled(read_mesh(argv[1]), 4.0f);
  const PinholeIntrinsics k = scaled_kinect(width);
  const std::vector<Eigen::Isometry3d> poses =
      test::orbit(Eigen::Vector3d::Zero(), 1.2, 0.4, frames);
  const std::vector<RgbdFrameFiles> files =
      test::write_trajectory_frames(mesh, k, poses, out + "/frames", seed);
  write_open3d_intrinsics(out + "/intrinsics.json", k);
  std::vector<ScanPose> truth;
  for (std::size_t i = 0; i < poses.size(); ++i) truth.push_back({files[i].depth, poses[i]});
  write_pose_text(out + "/gt_poses.txt", truth);
  write_mesh(out + "/gt_mesh.ply", mesh);
  write_mesh(out + "/gt_observed_frame0.ply", observed_part(mesh, k, poses, poses[0].inverse()));
  Eigen::Vector3f lo = mesh.vertices[0], hi = lo;
  for (const Eigen::Vector3f& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  std::printf("%zu %u %u %.1f %.6f\n", files.size(), k.width, k.height, k.fx,
              double((hi - lo).norm()));
  return 0;
}
