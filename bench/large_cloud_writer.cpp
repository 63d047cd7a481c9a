// Writes a synthetic terrain-like cloud (binary PCD, xyz + rgb) of N points for the large-data
// viewer figures (bench/viewer_large_cloud.sh): a rolling 500 m square ground, 2 cm of noise.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/pcd/pcd.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: large_cloud_writer POINTS OUT.pcd\n");
    return 2;
  }
  const std::size_t n = std::strtoull(argv[1], nullptr, 10);
  cloudforge::PointCloud cloud;
  cloud.points.resize(n);
  cloud.colors.resize(n);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.0f, 500.0f);
  std::normal_distribution<float> noise(0.0f, 0.02f);
  for (std::size_t i = 0; i < n; ++i) {
    const float x = u(rng), y = u(rng);
    const float z = 5.0f * std::sin(x * 0.02f) * std::cos(y * 0.03f) + noise(rng);
    cloud.points[i] = {x, y, z};
    const auto shade = static_cast<std::uint8_t>(std::clamp(128.0f + 20.0f * z, 0.0f, 255.0f));
    cloud.colors[i] = {shade, static_cast<std::uint8_t>(255 - shade), 96};
  }
  cloud.set_unorganized();
  try {
    cloudforge::write_pcd(argv[2], cloud);
  } catch (const cloudforge::Error& e) {
    std::fprintf(stderr, "large_cloud_writer: %s\n", e.what());
    return 1;
  }
  return 0;
}
