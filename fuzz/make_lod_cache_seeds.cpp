// Writes small valid LOD cache files into the folder given (the lod_cache fuzzer's seeds): clouds
// with and without colours, normals and fields, a label field among them.
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "cloudforge/viewer/lod_cache.hpp"

int main(int argc, char** argv) {
  using namespace cloudforge;
  using namespace cloudforge::viewer;
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_lod_cache_seeds FOLDER\n");
    return 2;
  }
  const struct {
    std::size_t points, leaf;
    std::uint32_t grid;
    bool colors, normals, fields;
  } shapes[] = {{1, 10, 2, false, false, false},
                {300, 40, 4, true, false, false},
                {2000, 64, 3, true, true, true},
                {5000, 500, 8, false, false, true}};
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  int i = 0;
  for (const auto& shape : shapes) {
    PointCloud cloud;
    for (std::size_t k = 0; k < shape.points; ++k) {
      cloud.points.emplace_back(u(rng), u(rng), u(rng) * 0.1f);
      if (shape.colors) cloud.colors.push_back({static_cast<std::uint8_t>(k), 7, 9});
      if (shape.normals) cloud.normals.emplace_back(0.0f, 0.0f, 1.0f);
      if (shape.fields) cloud.intensity.push_back(u(rng));
    }
    if (shape.fields) {
      Attribute& ids = cloud.extra.add("cluster_id", ScalarType::Int32, 1, shape.points);
      for (std::size_t k = 0; k < shape.points; ++k) ids.set(k, 0, static_cast<double>(k % 5));
    }
    std::vector<std::uint32_t> all(shape.points);
    for (std::size_t k = 0; k < all.size(); ++k) all[k] = static_cast<std::uint32_t>(k);
    const PointLayout layout = layout_of(cloud, all);
    const LodOptions options{.max_leaf_points = shape.leaf, .grid_resolution = shape.grid};
    const LodTree tree = build_lod_tree(cloud.points, options);
    nlohmann::json fields = nlohmann::json::array();
    for (const ScalarField& f : layout.fields) {
      nlohmann::json field = {{"name", f.name}, {"min", f.min}, {"max", f.max}};
      if (f.label) {
        field["label"] = true;
        field["labels"] = f.labels;
        field["label_count"] = f.label_count;
      }
      fields.push_back(field);
    }
    const nlohmann::json info = {
        {"name", "seed"},
        {"kind", "cloud"},
        {"format", "pcd"},
        {"encoding", "binary"},
        {"file_fields", {"x"}},
        {"points_in_file", shape.points},
        {"points", shape.points},
        {"triangles", 0},
        {"colors", shape.colors},
        {"normals", shape.normals},
        {"fields", fields},
        {"bbox", {{"min", {0, 0, 0}}, {"max", {1, 1, 1}}}},
        {"lod", {{"nodes", tree.nodes.size()}, {"points", shape.points}, {"from_cache", false}}}};
    const LodCacheKey key{.content_hash = 0x1234u + static_cast<unsigned>(i),
                          .file_size = shape.points * 12,
                          .stamp = {},
                          .options = options};
    const std::vector<std::byte> bytes =
        encode_lod_cache(tree, key, info, layout, [&](std::size_t node, std::span<std::byte> out) {
          const LodNode& n = tree.nodes[node];
          encode_points_into(cloud, std::span(tree.indices).subspan(n.begin, n.point_count()),
                             layout, out);
        });
    std::ofstream(std::string(argv[1]) + "/seed" + std::to_string(i++) + ".cloudforge-lod",
                  std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()),
               static_cast<std::streamsize>(bytes.size()));
  }
  return 0;
}
