#pragma once
// The files a server may show, loaded on first use and kept in memory with their encoded
// geometry and, for clouds above the point budget, their LOD tree (built once, then cached).
#include <cstddef>
#include <filesystem>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/triangle_mesh.hpp"
#include "cloudforge/viewer/geometry_encoding.hpp"
#include "cloudforge/viewer/lod_cache.hpp"
#include "cloudforge/viewer/lod_octree.hpp"

namespace cloudforge::viewer {

constexpr std::size_t kDefaultPointBudget = 5000000;  // points sent whole; above: LOD streaming
constexpr std::size_t kDefaultFaceBudget = 500000;  // faces sent alone; above: a coarse mesh first

struct CoarseMesh;  // coarse_mesh.hpp

// One file as the viewer sees it.
struct LoadedLayer {
  std::string name;
  std::filesystem::path path;
  bool is_mesh = false;
  PointCloud cloud;  // a mesh's vertices (with normals, colours, fields); empty on a warm open
  std::vector<Triangle> triangles;
  std::vector<std::uint32_t> sent;  // indices of the points sent: finite ones (all of a mesh)
  PointLayout layout;
  std::optional<LodTree> lod;                     // clouds with more points than the budget
  bool lod_from_cache = false;                    // read from its on-disk cache, not built
  std::shared_ptr<const LodCacheFile> lod_cache;  // where node blobs are served from, if kept
  std::vector<std::string> notes;                 // one line each, for stderr (an ignored cache...)
  std::vector<std::byte> points_blob;             // every sent point (empty when streamed by LOD)
  std::vector<std::byte> triangles_blob;
  nlohmann::json info;  // name, kind, counts, fields, bbox, lod summary
};

// Reads a cloud or mesh for viewing (OBJ and PLY with faces are meshes, the rest clouds) and
// encodes it; builds the LOD tree when more than `point_budget` points would be sent. A cloud
// with a valid LOD cache (see lod_cache.hpp) is served from it without reading the file. Throws
// IoError / InvalidArgument for unreadable files.
std::shared_ptr<const LoadedLayer> load_layer(const std::filesystem::path& path, std::string name,
                                              std::size_t point_budget);

// LOD node `node`'s point blob and what keeps its bytes alive: the mapped cache's range, else
// encoded now from the cloud. Throws IoError when the cache's bytes were damaged since.
struct NodeBlob {
  std::shared_ptr<const void> owner;
  std::span<const std::byte> bytes;
};
NodeBlob lod_node_blob(const std::shared_ptr<const LoadedLayer>& layer, std::size_t node);

// The LOD hierarchy as JSON for the viewer: per node its box, spacing, point count, children.
nlohmann::json lod_hierarchy_json(const LoadedLayer& layer);

class LayerStore {
 public:
  explicit LayerStore(std::size_t point_budget = kDefaultPointBudget,
                      std::size_t face_budget = kDefaultFaceBudget)
      : budget_(point_budget), face_budget_(face_budget) {}

  // Registers a file (its canonical path; the same file twice gives the same id). Throws IoError
  // when it does not exist.
  std::size_t add(const std::filesystem::path& file, std::string name = {});
  // The loaded layer (reading it on first use, other layers stay usable meanwhile); throws
  // InvalidArgument for an unknown id and the reader's error for a bad file (every time).
  std::shared_ptr<const LoadedLayer> get(std::size_t id);
  // A mesh layer's coarse version when it has more faces than the face budget, else null; its
  // build starts on a background thread when the layer is loaded (so it overlaps the page
  // opening) and it is kept with the layer. Throws as get() does.
  std::shared_ptr<const CoarseMesh> coarse(std::size_t id);
  // [{id, name}] in registration order.
  nlohmann::json list() const;
  std::size_t size() const;
  std::size_t point_budget() const { return budget_; }
  std::size_t face_budget() const { return face_budget_; }

 private:
  struct Slot {
    std::filesystem::path path;
    std::string name;
    std::mutex loading;
    std::shared_ptr<const LoadedLayer> loaded;
    std::mutex coarsening;  // held while waiting for the coarse mesh; get() is not held up
    std::future<std::shared_ptr<const CoarseMesh>> coarse_build;  // waited for on destruction
    std::shared_ptr<const CoarseMesh> coarse;
  };
  Slot& slot(std::size_t id);
  std::size_t budget_;
  std::size_t face_budget_;
  mutable std::mutex mutex_;
  std::vector<std::unique_ptr<Slot>> slots_;
};

}  // namespace cloudforge::viewer
