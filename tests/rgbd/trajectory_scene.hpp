#pragma once
// A known camera trajectory around a mesh, rendered as a Kinect would see it: 16-bit millimetre
// depth with axial noise growing with z squared (Nguyen et al. 2012: sigma = 1.2 mm + 1.9 mm *
// (z - 0.4 m)^2), and colour from a smooth pattern on the surface. Ground truth of the tracked
// fusion's tests and bench.
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "cloudforge/core/camera.hpp"
#include "cloudforge/core/split_mix.hpp"
#include "cloudforge/core/triangle_mesh.hpp"
#include "cloudforge/io/image/image_io.hpp"
#include "cloudforge/rgbd/fusion.hpp"
#include "cloudforge/rgbd/rasterize.hpp"

namespace cloudforge::test {

// Kinect's axial depth noise at depth z (metres).
inline double kinect_sigma(double z) {
  return 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4);
}

// A camera at `position` looking at `target` (z forward, y down, world y up).
inline Eigen::Isometry3d camera_looking_at(const Eigen::Vector3d& position,
                                           const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - position).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitY()).normalized();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() << x, z.cross(x), z;
  pose.translation() = position;
  return pose;
}

// `frames` cameras on a full circle of `radius` around `centre`, `height` above it and bobbing
// by a tenth of the radius, each looking at the centre.
inline std::vector<Eigen::Isometry3d> orbit(const Eigen::Vector3d& centre, double radius,
                                            double height, std::size_t frames) {
  std::vector<Eigen::Isometry3d> poses;
  for (std::size_t i = 0; i < frames; ++i) {
    const double a = 2 * std::numbers::pi * double(i) / double(frames);
    const Eigen::Vector3d p =
        centre + Eigen::Vector3d(radius * std::sin(a), height + 0.1 * radius * std::sin(3 * a),
                                 radius * std::cos(a));
    poses.push_back(camera_looking_at(p, centre));
  }
  return poses;
}

// A smooth colour pattern over space (so the photometric term has gradients to follow).
inline Rgb8 surface_pattern(const Eigen::Vector3f& p) {
  auto channel = [](double x) { return static_cast<std::uint8_t>(std::lround(127.5 + 100 * x)); };
  return {channel(std::sin(25 * p.x())), channel(std::sin(25 * p.y() + 1)),
          channel(std::cos(25 * p.z()))};
}

// A standard normal draw (Box-Muller on SplitMix64, the same on every platform).
inline double normal_draw(SplitMix64& rng) {
  const double u1 = (double(rng.next() >> 11) + 0.5) / 9007199254740992.0;
  const double u2 = double(rng.next() >> 11) / 9007199254740992.0;
  return std::sqrt(-2 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);
}

// Renders each pose, adds the depth noise (seeded) and writes DIR/frame_NNN_depth.png and
// _rgb.png; returns the frame files in order.
inline std::vector<RgbdFrameFiles> write_trajectory_frames(
    const TriangleMesh& mesh, const PinholeIntrinsics& k,
    const std::vector<Eigen::Isometry3d>& poses, const std::string& dir, std::uint64_t seed) {
  SplitMix64 rng(seed);
  RenderOptions render;
  render.shader = [](const Eigen::Vector3f& p, std::uint32_t, const Eigen::Vector3f&) {
    return surface_pattern(p);
  };
  render.depth_type = PixelType::Float32;
  std::vector<RgbdFrameFiles> files;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const RenderedRgbd r = render_rgbd(mesh, Camera{k, poses[i]}, render);
    Image depth = Image::make(k.width, k.height, 1, PixelType::UInt16);
    for (std::uint32_t v = 0; v < k.height; ++v) {
      for (std::uint32_t u = 0; u < k.width; ++u) {
        const double z = r.depth.at<float>(u, v);
        const double noisy = z > 0 ? z + kinect_sigma(z) * normal_draw(rng) : 0;
        depth.at<std::uint16_t>(u, v) =
            noisy > 0 ? static_cast<std::uint16_t>(std::lround(noisy * 1000)) : std::uint16_t{0};
      }
    }
    char stem[32];
    std::snprintf(stem, sizeof stem, "/frame_%03zu", i);
    files.push_back({dir + stem + "_depth.png", dir + stem + "_rgb.png"});
    write_image(files.back().depth, depth);
    write_image(files.back().colour, r.colour);
  }
  return files;
}

// The mesh scaled by `scale` about its bounding-box centre, which moves to the origin.
inline TriangleMesh centred_and_scaled(TriangleMesh mesh, float scale) {
  Eigen::Vector3f lo = mesh.vertices[0], hi = lo;
  for (const Eigen::Vector3f& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const Eigen::Vector3f centre = 0.5f * (lo + hi);
  for (Eigen::Vector3f& v : mesh.vertices) v = (v - centre) * scale;
  mesh.vertex_normals.clear();
  return mesh;
}

}  // namespace cloudforge::test
