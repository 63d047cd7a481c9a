// Writes small valid LOD cache files into the folder given (the lod_cache fuzzer's seeds).
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "cloudforge/viewer/lod_cache.hpp"

int main(int argc, char** argv) {
  using namespace cloudforge::viewer;
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_lod_cache_seeds FOLDER\n");
    return 2;
  }
  const struct {
    std::size_t points, leaf;
    std::uint32_t grid;
  } shapes[] = {{0, 10, 2}, {1, 10, 2}, {300, 40, 4}, {2000, 64, 3}, {5000, 500, 8}};
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  int i = 0;
  for (const auto& shape : shapes) {
    std::vector<Eigen::Vector3f> points(shape.points);
    for (auto& p : points) p = {u(rng), u(rng), u(rng) * 0.1f};
    const LodOptions options{.max_leaf_points = shape.leaf, .grid_resolution = shape.grid};
    const LodCacheKey key{.content_hash = 0x1234u + static_cast<unsigned>(i),
                          .file_size = shape.points * 12,
                          .cloud_size = shape.points,
                          .options = options};
    const std::vector<std::byte> bytes = encode_lod_cache(build_lod_tree(points, options), key);
    std::ofstream(std::string(argv[1]) + "/seed" + std::to_string(i++) + ".cloudforge-lod",
                  std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()),
               static_cast<std::streamsize>(bytes.size()));
  }
  return 0;
}
