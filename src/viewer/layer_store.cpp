// Loading files for the viewer: read, pick the points to send, encode, build LOD when too big.
#include "cloudforge/viewer/layer_store.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cloudforge/core/content_hash.hpp"
#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/format.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/viewer/coarse_mesh.hpp"
#include "cloudforge/viewer/lod_cache.hpp"

namespace cloudforge::viewer {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json bbox_json(const PointCloud& cloud, const std::vector<std::uint32_t>& indices) {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
  Eigen::Vector3f hi = -lo;
  for (std::uint32_t i : indices) {
    if (!is_finite(cloud.points[i])) continue;
    lo = lo.cwiseMin(cloud.points[i]);
    hi = hi.cwiseMax(cloud.points[i]);
  }
  if (lo.x() > hi.x()) lo = hi = Eigen::Vector3f::Zero();
  return {{"min", {lo.x(), lo.y(), lo.z()}}, {"max", {hi.x(), hi.y(), hi.z()}}};
}

json info_json(const LoadedLayer& layer, const FileDescription& description) {
  json fields = json::array();
  for (const ScalarField& f : layer.layout.fields) {
    json field = {{"name", f.name}, {"min", f.min}, {"max", f.max}};
    if (f.label) {
      // What the legend lists; label_count_capped: more distinct values than were counted.
      field["label"] = true;
      field["labels"] = f.labels;
      field["label_count"] = f.label_count;
      field["label_count_capped"] = f.label_count > kMaxCountedLabels;
    }
    fields.push_back(field);
  }
  json file_fields = json::array();
  for (const FieldInfo& f : description.fields) {
    file_fields.push_back(f.count == 1 ? f.name : f.name + "[" + std::to_string(f.count) + "]");
  }
  json info = {
      {"name", layer.name},
      {"kind", layer.is_mesh ? "mesh" : "cloud"},
      {"format", std::string(format_name(description.format))},
      {"encoding", std::string(encoding_name(description.encoding))},
      {"file_fields", file_fields},
      {"points_in_file", layer.cloud.size()},
      {"points", layer.sent.size()},
      {"triangles", layer.triangles.size()},
      {"colors", layer.layout.colors},
      {"normals", layer.layout.normals},
      {"fields", fields},
      {"bbox", bbox_json(layer.cloud, layer.sent)},
      {"lod", nullptr},
  };
  if (layer.cloud.is_organized()) info["organized"] = {layer.cloud.width, layer.cloud.height};
  if (layer.lod) {
    info["lod"] = {{"nodes", layer.lod->nodes.size()},
                   {"points", layer.lod->point_count},
                   {"from_cache", layer.lod_from_cache}};
  }
  return info;
}

// Nodes small enough that the budget holds ~20 of them; an inner node's grid keeps about as
// many points of a surface (grid^2 cells, ~3 points each) as a leaf holds.
LodOptions lod_options_for(std::size_t point_budget) {
  LodOptions options;
  options.max_leaf_points = std::clamp<std::size_t>(point_budget / 20, 500, 50000);
  options.grid_resolution = static_cast<std::uint32_t>(
      std::clamp(std::sqrt(static_cast<double>(options.max_leaf_points) / 3.0), 8.0, 128.0));
  return options;
}

// Indices of the finite points (every point of a mesh, whose triangles index them all), in
// order; counted then filled chunk by chunk in parallel (a big cloud's open waits on this).
std::vector<std::uint32_t> sent_points(const PointCloud& cloud, bool is_mesh) {
  constexpr std::size_t kChunk = std::size_t{1} << 16;
  const std::size_t n = cloud.size();
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  auto keep = [&](std::size_t i) { return is_mesh || is_finite(cloud.points[i]); };
  std::vector<std::size_t> start(chunks + 1, 0);
  parallel_for(chunks, 1, [&](std::size_t b, std::size_t e) {
    for (std::size_t c = b; c < e; ++c) {
      for (std::size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i)
        start[c + 1] += keep(i);
    }
  });
  for (std::size_t c = 0; c < chunks; ++c) start[c + 1] += start[c];
  std::vector<std::uint32_t> sent(start[chunks]);
  parallel_for(chunks, 1, [&](std::size_t b, std::size_t e) {
    for (std::size_t c = b; c < e; ++c) {
      std::uint32_t* out = sent.data() + start[c];
      for (std::size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) {
        if (keep(i)) *out++ = static_cast<std::uint32_t>(i);
      }
    }
  });
  return sent;
}

// Notes said twice (by the cache read and its rewrite) are printed once.
void drop_repeated(std::vector<std::string>& notes) {
  std::vector<std::string> once;
  for (std::string& note : notes) {
    if (std::find(once.begin(), once.end(), note) == once.end()) once.push_back(std::move(note));
  }
  notes = std::move(once);
}

// A warm open: the tree, the info and the node blobs all come from the cache.
void serve_from_cache(LoadedLayer& layer, std::shared_ptr<const LodCacheFile> cache) {
  const LodCacheContents& contents = cache->contents();
  layer.lod = contents.tree;
  layer.layout = contents.layout;
  layer.info = contents.info;
  layer.info["name"] = layer.name;
  layer.info["lod"]["from_cache"] = true;
  layer.lod_from_cache = true;
  layer.lod_cache = std::move(cache);
}

// Writes the cache of a cold open (node blobs in node order, the info) and serves from it.
void keep_lod_cache(LoadedLayer& layer, const std::pair<std::uint64_t, SourceStamp>& before,
                    const LodOptions& options) {
  if (lod_cache_places(layer.path, &layer.notes).empty()) return;  // CLOUDFORGE_LOD_CACHE=off
  LodCacheKey key{hash_file_content(layer.path), before.first, before.second, options};
  if (source_stamp(layer.path) != before) {
    layer.notes.push_back("LOD cache not kept: " + layer.path.string() + " changed while read");
    return;
  }
  const LodTree& tree = *layer.lod;
  const std::vector<std::byte> bytes =
      encode_lod_cache(tree, key, layer.info, layer.layout, [&](std::size_t i, auto out) {
        const LodNode& n = tree.nodes[i];
        encode_points_into(layer.cloud, std::span(tree.indices).subspan(n.begin, n.point_count()),
                           layer.layout, out);
      });
  layer.lod_cache = write_lod_cache(layer.path, bytes, &layer.notes);
}

bool is_mesh_file(const fs::path& path) {
  const FileFormat format = format_from_extension(path.string());
  return format == FileFormat::Obj || format == FileFormat::Ply || format == FileFormat::Gltf;
}

}  // namespace

std::shared_ptr<const LoadedLayer> load_layer(const fs::path& path, std::string name,
                                              std::size_t point_budget) {
  auto layer = std::make_shared<LoadedLayer>();
  layer->name = name.empty() ? path.filename().string() : std::move(name);
  layer->path = path;
  const auto before = source_stamp(path);  // a file changed while read is not cached
  // Only a cloud (a PLY without faces too) above the budget ever gets a cache.
  auto cache = open_lod_cache(path, lod_options_for(point_budget), &layer->notes);
  if (cache && cache->contents().tree.point_count > point_budget) {
    serve_from_cache(*layer, std::move(cache));
    return layer;
  }
  FileDescription description;
  if (is_mesh_file(path)) {
    TriangleMesh mesh = read_mesh(path.string(), &description);
    mesh.validate();
    layer->is_mesh = !mesh.triangles.empty();
    layer->triangles = std::move(mesh.triangles);
    layer->cloud = std::move(mesh).to_point_cloud();
  } else {
    layer->cloud = read_point_cloud(path.string(), &description);
  }
  const PointCloud& cloud = layer->cloud;
  if (cloud.size() >= std::numeric_limits<std::uint32_t>::max()) {
    throw IoError(path.string(), "more than 2^32-2 points cannot be viewed");
  }
  layer->sent = sent_points(cloud, layer->is_mesh);
  layer->layout = layout_of(cloud, layer->sent);
  if (!layer->is_mesh && layer->sent.size() > point_budget) {
    const LodOptions options = lod_options_for(point_budget);
    layer->lod = build_lod_tree(cloud.points, options);
    layer->info = info_json(*layer, description);
    keep_lod_cache(*layer, before, options);
    drop_repeated(layer->notes);
  } else {
    layer->points_blob = encode_points(cloud, layer->sent, layer->layout);
    layer->triangles_blob = encode_triangles(layer->triangles);
    layer->info = info_json(*layer, description);
  }
  return layer;
}

NodeBlob lod_node_blob(const std::shared_ptr<const LoadedLayer>& layer, std::size_t node) {
  if (!layer->lod || node >= layer->lod->nodes.size()) {
    throw InvalidArgument("node", "no LOD node " + std::to_string(node));
  }
  if (layer->lod_cache) return {layer, layer->lod_cache->node_blob(node)};
  const LodNode& n = layer->lod->nodes[node];
  const std::span<const std::uint32_t> ids(layer->lod->indices.data() + n.begin, n.point_count());
  auto blob =
      std::make_shared<std::vector<std::byte>>(encode_points(layer->cloud, ids, layer->layout));
  return {blob, *blob};
}

json lod_hierarchy_json(const LoadedLayer& layer) {
  json nodes = json::array();
  if (!layer.lod) return {{"nodes", nodes}};
  for (const LodNode& n : layer.lod->nodes) {
    nodes.push_back({{"min", {n.min.x(), n.min.y(), n.min.z()}},
                     {"size", n.size},
                     {"spacing", n.spacing},
                     {"depth", n.depth},
                     {"points", n.point_count()},
                     {"children", n.children}});
  }
  return {{"nodes", nodes}, {"points", layer.lod->point_count}};
}

std::size_t LayerStore::add(const fs::path& file, std::string name) {
  check_regular_file(file.string());  // "no such file", "is a directory", "is a FIFO"...
  std::error_code ec;
  const fs::path canonical = fs::canonical(file, ec);
  if (ec) throw IoError(file.string(), ec.message());
  std::lock_guard lock(mutex_);
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    if (slots_[i]->path == canonical) return i;
  }
  auto slot = std::make_unique<Slot>();
  slot->path = canonical;
  slot->name = name.empty() ? canonical.filename().string() : std::move(name);
  slots_.push_back(std::move(slot));
  return slots_.size() - 1;
}

LayerStore::Slot& LayerStore::slot(std::size_t id) {
  std::lock_guard lock(mutex_);
  if (id >= slots_.size()) throw InvalidArgument("layer", "no layer " + std::to_string(id));
  return *slots_[id];
}

std::shared_ptr<const LoadedLayer> LayerStore::get(std::size_t id) {
  Slot& s = slot(id);
  // One loader per file; readers of other layers are not held up.
  std::lock_guard loading(s.loading);
  if (s.loaded) return s.loaded;
  s.loaded = load_layer(s.path, s.name, budget_);
  if (s.loaded->triangles.size() > face_budget_) {
    std::lock_guard coarsening(s.coarsening);
    s.coarse_build = std::async(std::launch::async, [layer = s.loaded, faces = face_budget_] {
      return build_coarse_mesh(*layer, coarse_target_faces(faces));
    });
  }
  return s.loaded;
}

std::shared_ptr<const CoarseMesh> LayerStore::coarse(std::size_t id) {
  get(id);  // loads the layer (and starts the build) on first use
  Slot& s = slot(id);
  std::lock_guard coarsening(s.coarsening);
  if (s.coarse_build.valid()) s.coarse = s.coarse_build.get();
  return s.coarse;
}

json LayerStore::list() const {
  std::lock_guard lock(mutex_);
  json out = json::array();
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    out.push_back({{"id", i}, {"name", slots_[i]->name}});
  }
  return out;
}

std::size_t LayerStore::size() const {
  std::lock_guard lock(mutex_);
  return slots_.size();
}

}  // namespace cloudforge::viewer
