#pragma once
// The simplified stand-in of a big mesh layer: sent first so the page draws at once, then
// replaced by the full mesh. Made by vertex clustering (mesh/simplify_clustering.hpp).
#include <cstddef>
#include <memory>
#include <vector>

#include "cloudforge/viewer/layer_store.hpp"

namespace cloudforge::viewer {

constexpr std::size_t kCoarseTargetFaces = 200000;  // what a software renderer draws quickly

struct CoarseMesh {
  std::size_t vertices = 0;
  std::size_t triangles = 0;
  double cell_size = 0;                   // the clustering voxel's edge (file units)
  std::vector<std::byte> points_blob;     // the full layer's layout: same flags and fields
  std::vector<std::byte> triangles_blob;  // uint32 x 3t into points_blob
};

// The faces a coarse mesh aims at for a layer store's face budget: kCoarseTargetFaces, or
// fewer under a small budget (never more than half of it, so the coarse is worth sending).
std::size_t coarse_target_faces(std::size_t face_budget);

// `layer`'s mesh clustered with a cell chosen from its surface area to leave about
// `target_faces` faces (retried with a corrected cell when far off); colours, normals and
// fields are averaged per cell. Null when the layer is no mesh, has non-finite vertices (the
// clustering refuses them) or the result is not smaller than the mesh.
std::shared_ptr<const CoarseMesh> build_coarse_mesh(const LoadedLayer& layer,
                                                    std::size_t target_faces);

}  // namespace cloudforge::viewer
