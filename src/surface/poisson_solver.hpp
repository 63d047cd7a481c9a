#pragma once
// The screened Poisson system of one octree depth and its conjugate-gradient solve, and the
// evaluation of the solved indicator function anywhere in the cube.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "surface/poisson_octree.hpp"

namespace cloudforge::surface::detail {

struct SolveSettings {
  double screening = 4;    // alpha
  double sample_area = 0;  // unit-cube area each sample stands for
  std::size_t max_iterations = 60;
  double tolerance = 1e-4;
};

struct SolveReport {
  double residual = 0;  // |r| / |b| over the solved corners
  std::size_t iterations = 0;
};

// Fills level.solution: prolonged from `coarser` (null for the first, complete depth; its
// corners all solved, zero-flux boundary), then the free corners solved by Jacobi-preconditioned
// conjugate gradients; the fixed corners keep the coarser depth's values.
SolveReport solve_level(Level& level, const Level* coarser, const Samples& samples,
                        const SolveSettings& settings);

// chi at a corner of the finest lattice (coordinates at depth `finest`), from the deepest level
// whose kept cells contain it.
float evaluate_corner(const std::vector<Level>& levels, int finest,
                      const std::array<std::uint32_t, 3>& corner);

// chi at unit-cube position p, from the deepest level whose kept cells contain it.
float evaluate_point(const std::vector<Level>& levels, const Eigen::Vector3f& p);

// Per corner of `level`: the samples' trilinear weights summed (the sampling density kernel).
std::vector<float> splat_counts(const Level& level, const Samples& samples);

// Whether the level keeps the cell holding unit-cube position p.
bool level_has(const Level& level, const Eigen::Vector3f& p);

// The trilinear interpolation of per-corner `values` of `level` at unit-cube position p; 0 where
// the level keeps no cell.
float interpolate(const Level& level, const std::vector<float>& values, const Eigen::Vector3f& p);

}  // namespace cloudforge::surface::detail
