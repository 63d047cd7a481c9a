#pragma once
// Connected parts of a mesh (faces joined through shared edges) and removing the small ones:
// scanner debris, floating bits of a reconstruction.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge {

struct MeshComponents {
  std::vector<std::uint32_t> face_labels;  // per face; components numbered by their first face
  std::vector<std::size_t> face_counts;    // per component
  std::vector<double> areas;               // per component, square metres
  std::size_t count() const { return face_counts.size(); }
};

// Faces are connected when they share an edge (two vertex indices; a single shared vertex does
// not join them). Throws InvalidArgument for an index out of range. Deterministic; O(n log n).
MeshComponents connected_components(const TriangleMesh& mesh);

struct RemoveComponentsOptions {
  std::size_t min_faces = 0;  // components with fewer faces are removed
  double min_area = 0;        // square metres (>= 0); components with less area are removed
  // (0, 1] or 0 = off: components with less than this share of the largest one's area are removed
  double min_area_fraction = 0;
};

struct RemoveComponentsResult {
  TriangleMesh mesh;  // the faces kept in input order, the vertices they use in input order
  std::size_t components_removed = 0;
  std::size_t faces_removed = 0;
  std::size_t components_kept = 0;
};

// Removes every component that fails any of the thresholds. Throws InvalidArgument for bad
// thresholds or an index out of range.
RemoveComponentsResult remove_small_components(const TriangleMesh& mesh,
                                               const RemoveComponentsOptions& options);

}  // namespace cloudforge
