#pragma once
// The iso-surface of the solved octree function, extracted on the finest lattice wherever the
// surface runs (marching tetrahedra, one value per lattice corner, so no cracks between depths).
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/triangle_mesh.hpp"
#include "surface/poisson_octree.hpp"

namespace cloudforge::surface::detail {

struct IsoSurface {
  std::vector<Eigen::Vector3f> vertices;  // unit-cube coordinates
  std::vector<Triangle> triangles;        // counter-clockwise seen from above iso
};

// The surface chi == iso through the finest level's cells and, where it leaves them (over holes
// in the samples), through finest-lattice cells evaluated from coarser depths, followed cell by
// cell so every component that touches the samples is closed. `sample_cells`: the samples'
// cells at the finest depth (ascending), which also seed the surface where that depth keeps none.
IsoSurface extract_iso_surface(const std::vector<Level>& levels,
                               const std::vector<std::uint64_t>& sample_cells, float iso);

}  // namespace cloudforge::surface::detail
