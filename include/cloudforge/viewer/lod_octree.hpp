#pragma once
// Level of detail for clouds larger than the viewer's point budget (Potree's scheme): an octree
// whose inner nodes keep a grid-subsampled share of their points and pass the rest down, so every
// finite point lives in exactly one node and a coarse-to-fine cut looks like the whole cloud.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace cloudforge::viewer {

struct LodOptions {
  std::size_t max_leaf_points = 50000;  // points; a node holding more is split
  std::uint32_t grid_resolution = 128;  // cells per edge; an inner node keeps one point per cell
};

struct LodNode {
  static constexpr std::uint32_t kNone = 0xffffffffu;
  Eigen::Vector3d min = Eigen::Vector3d::Zero();  // metres, the cube's lowest corner
  double size = 0;                                // metres, the cube's edge
  double spacing = 0;                             // metres, typical gap between its points
  std::uint32_t depth = 0;
  std::uint32_t parent = kNone;
  std::vector<std::uint32_t> children;  // child node ids (empty for a leaf)
  std::uint32_t begin = 0, end = 0;     // its points: LodTree::indices[begin, end)
  std::size_t point_count() const { return end - begin; }
};

struct LodTree {
  std::vector<LodNode> nodes;          // root first, level by level
  std::vector<std::uint32_t> indices;  // point indices, contiguous per node
  std::size_t point_count = 0;         // finite points covered (each exactly once)
};

// Builds the tree over the finite points. O(n * depth) time, 4 bytes per point of index plus a
// byte per point while building. Deterministic. Throws InvalidArgument for max_leaf_points == 0
// or grid_resolution outside [2, 1024].
LodTree build_lod_tree(std::span<const Eigen::Vector3f> points, const LodOptions& options = {});

}  // namespace cloudforge::viewer
