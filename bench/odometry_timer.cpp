// cloudforge's side of bench/compare_odometry.sh: RGB-D odometry on the grabber frames of
// RGBD_DIR (pairs 1 -> 0 and 2 -> 1, source the later frame) and on a synthetic pair with a known
// pose (the tests' box room, tests/rgbd/rgbd_scene.hpp), each geometry only ("p2p") and hybrid
// (photometric_weight 0.05). Writes PNG copies of every frame into PNG_DIR (16-bit millimetre
// depth, 8-bit RGB) for the peer, which reads no TIFF, and reads its own frames back from them,
// so both sides see the same millimetre depth. Prints one line per pair and mode:
//   "PAIR MODE SECONDS STATUS M00 M01 M02 M03 M10 ... M23" (the 3 x 4 source -> target matrix)
// and "synthetic truth - - M00 ... M23". SECONDS: median over REPEATS of estimate_rgbd_odometry
// on frames (pyramids included), after make_rgbd_frame.
//   odometry_timer RGBD_DIR REPEATS PNG_DIR [THREADS]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>
#include <vector>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/image/image_io.hpp"
#include "cloudforge/rgbd/intrinsics.hpp"
#include "cloudforge/rgbd/odometry.hpp"
#include "median_time.hpp"
#include "rgbd/rgbd_scene.hpp"

namespace {

using namespace cloudforge;

void print_pose(const char* pair, const char* mode, double seconds, const char* status,
                const Eigen::Isometry3d& t) {
  std::printf("%s %s %.6f %s", pair, mode, seconds, status);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) std::printf(" %.9f", t.matrix()(r, c));
  }
  std::printf("\n");
}

// The synthetic frame as the peer reads it: millimetre depth and 8-bit RGB.
void write_synthetic(const test::RenderedFrame& f, const std::string& base) {
  Image depth = Image::make(f.depth.width, f.depth.height, 1, PixelType::UInt16);
  Image rgb = Image::make(f.depth.width, f.depth.height, 3, PixelType::UInt8);
  for (std::uint32_t v = 0; v < f.depth.height; ++v) {
    for (std::uint32_t u = 0; u < f.depth.width; ++u) {
      depth.at<std::uint16_t>(u, v) =
          static_cast<std::uint16_t>(std::lround(f.depth.at<float>(u, v) * 1000));
      const auto g = static_cast<std::uint8_t>((f.colour.at<std::uint16_t>(u, v) + 128) / 257);
      for (std::uint32_t c = 0; c < 3; ++c) rgb.at<std::uint8_t>(u, v, c) = g;
    }
  }
  write_image(base + "_depth.png", depth);
  write_image(base + "_rgb.png", rgb);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: odometry_timer RGBD_DIR REPEATS PNG_DIR [THREADS]\n");
    return 2;
  }
  const std::string dir = argv[1], png = argv[3];
  const int repeats = std::atoi(argv[2]);
  if (argc > 4) set_thread_limit(std::strtoull(argv[4], nullptr, 10));
  const PinholeIntrinsics k =
      read_rgbd_calibration(dir + "/intrinsics.xml", {.width = 640, .height = 480}).depth;
  const std::vector<std::string> stamps = {"20121214T142255.814212", "20121214T142256.068683",
                                           "20121214T142256.332395"};
  for (const std::string& s : stamps) {
    const std::string base = dir + "/frame_" + s;
    write_image(png + "/frame_" + s + "_depth.png", read_image(base + "_depth.tiff"));
    write_image(png + "/frame_" + s + "_rgb.png", read_image(base + "_rgb.tiff"));
  }
  // The tests' box room seen from the origin and from a camera 6.7 cm and 2 degrees away.
  Eigen::Isometry3d target_pose = Eigen::Isometry3d::Identity();
  target_pose.linear() =
      Eigen::AngleAxisd(2.0 * std::numbers::pi / 180, Eigen::Vector3d(0.3, -1, 0.2).normalized())
          .matrix();
  target_pose.translation() = Eigen::Vector3d(0.04, -0.02, 0.05);
  const test::RgbdScene room = test::box_room();
  write_synthetic(test::render(room, k, Eigen::Isometry3d::Identity()), png + "/synthetic_0");
  write_synthetic(test::render(room, k, target_pose), png + "/synthetic_1");

  auto load = [&](const std::string& name) {
    const Image depth = read_image(png + "/" + name + "_depth.png");
    const Image rgb = read_image(png + "/" + name + "_rgb.png");
    return make_rgbd_frame(depth, &rgb, k, {.max_depth = 4.0});
  };
  struct Pair {
    const char* name;
    std::string source, target;
  };
  const std::vector<Pair> pairs = {{"real_1to0", "frame_" + stamps[1], "frame_" + stamps[0]},
                                   {"real_2to1", "frame_" + stamps[2], "frame_" + stamps[1]},
                                   {"synthetic", "synthetic_0", "synthetic_1"}};
  print_pose("synthetic", "truth", 0, "-", target_pose.inverse());
  for (const Pair& p : pairs) {
    const RgbdFrame source = load(p.source), target = load(p.target);
    for (const double weight : {0.0, 0.05}) {
      const OdometryOptions options{.photometric_weight = weight};
      OdometryResult result;
      const double seconds = median_seconds(
          repeats, [&] { result = estimate_rgbd_odometry(source, target, options); });
      print_pose(p.name, weight > 0 ? "hybrid" : "p2p", seconds,
                 result.tracked() ? "tracked" : "lost", result.transform);
    }
  }
  return 0;
}
