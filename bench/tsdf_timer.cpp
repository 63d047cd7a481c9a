// cloudforge's side of bench/compare_tsdf.sh: fuses the three grabber frames of RGBD_DIR
// (identity poses) REPEATS times into one TsdfVolume, writes the mesh to OUT.ply and PNG copies
// of the frames into PNG_DIR (for the peer, which reads no TIFF), and prints
//   "SECONDS_PER_FRAME EXTRACT_SECONDS VERTICES TRIANGLES BLOCKS MEMORY_BYTES"
//   tsdf_timer RGBD_DIR REPEATS VOXEL TRUNC MAX_DEPTH OUT.ply PNG_DIR [THREADS [STRIDE]]
// The frames are read before timing; the time per frame is the whole loop's over 3 * REPEATS.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/image/image_io.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/rgbd/intrinsics.hpp"
#include "cloudforge/rgbd/tsdf_volume.hpp"

int main(int argc, char** argv) {
  using namespace cloudforge;
  if (argc < 8) {
    std::fprintf(stderr,
                 "usage: tsdf_timer RGBD_DIR REPEATS VOXEL TRUNC MAX_DEPTH OUT.ply PNG_DIR "
                 "[THREADS [STRIDE]]\n");
    return 2;
  }
  const std::string dir = argv[1];
  const int repeats = std::atoi(argv[2]);
  if (argc > 8) set_thread_limit(std::strtoull(argv[8], nullptr, 10));
  const RgbdCalibration calibration =
      read_rgbd_calibration(dir + "/intrinsics.xml", {.width = 640, .height = 480});
  std::vector<Image> depths, colours;
  for (const char* stamp :
       {"20121214T142255.814212", "20121214T142256.068683", "20121214T142256.332395"}) {
    const std::string base = dir + "/frame_" + stamp;
    depths.push_back(read_image(base + "_depth.tiff"));
    colours.push_back(read_image(base + "_rgb.tiff"));
    const std::string png = std::string(argv[7]) + "/frame_" + stamp;
    write_image(png + "_depth.png", depths.back());
    write_image(png + "_rgb.png", colours.back());
  }
  TsdfVolume volume(
      {.voxel_length = std::atof(argv[3]),
       .sdf_trunc = std::atof(argv[4]),
       .depth_scale = calibration.depth_scale,
       .max_depth = std::atof(argv[5]),
       .allocation_stride = argc > 9 ? static_cast<std::uint32_t>(std::atoi(argv[9])) : 1U});
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  for (int r = 0; r < repeats; ++r) {
    for (std::size_t f = 0; f < depths.size(); ++f) {
      volume.integrate(depths[f], &colours[f], calibration.depth, Eigen::Isometry3d::Identity());
    }
  }
  const auto integrated = clock::now();
  const TriangleMesh mesh = volume.extract_mesh();
  const auto extracted = clock::now();
  write_mesh(argv[6], mesh);
  const double frames = 3.0 * repeats;
  std::printf("%.6f %.6f %zu %zu %zu %zu\n",
              std::chrono::duration<double>(integrated - start).count() / frames,
              std::chrono::duration<double>(extracted - integrated).count(), mesh.vertices.size(),
              mesh.triangles.size(), volume.block_count(), volume.memory_bytes());
  return 0;
}
