#pragma once
// Seeded synthetic shapes the tests build their clouds from. Every generator is deterministic:
// the same arguments give the same points, bit for bit, so expected values computed from them
// stay put. Directions on a sphere are normalised N(0, 1) triples (uniform over the sphere).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge::test {

// n points on the unit sphere about `centre`, each at radius 1 + sigma * N(0, 1).
PointCloud noisy_sphere(std::size_t n, float sigma, std::uint32_t seed,
                        Eigen::Vector3f centre = {0, 0, 0});

// n points on the sphere of `radius` about the origin, with their exact outward normals.
PointCloud sphere_with_normals(std::size_t n, float radius, std::uint32_t seed);

// n points on a bumpy sphere (radius 1 + 0.3 x y along the unit direction (x, y, z)): local shape
// that varies from point to point, for the feature descriptors.
PointCloud bumpy_sphere(std::size_t n, std::uint32_t seed);

// random_cloud(n, seed) (every array filled) with its points moved onto a noisy unit sphere
// shell (sigma 0.02), then far outliers planted (every 97th point from 7, at radius 3 to 6), NaN
// points (every 131st from 11) and exact duplicates (point i + 1 = point i, every 151st from 13).
// `planted`, when given, receives the indices of the points farther than 2.5 from the origin.
PointCloud planted_cloud(std::size_t n, std::uint32_t seed,
                         std::vector<std::size_t>* planted = nullptr);

// random_cloud(n, seed) with coordinate `axis` (0 x, 1 y, 2 z) of the points first,
// first + every, ... set to NaN.
PointCloud random_cloud_with_nans(std::size_t n, std::uint32_t seed, int axis, std::size_t first,
                                  std::size_t every);

// An open cylinder around the z axis: `around` points per ring of `radius`, `along` rings `step`
// apart from z = 0. Point i * along + j is angle i of ring j. No normals.
PointCloud cylinder(int around, int along, float radius, float step);

// A planar grid: point i * nv + j is origin + (du i) u + (dv j) v (i < nu, j < nv), every normal
// `normal` when given.
PointCloud plane_grid(const Eigen::Vector3f& origin, const Eigen::Vector3f& u,
                      const Eigen::Vector3f& v, int nu, int nv, float du, float dv,
                      std::optional<Eigen::Vector3f> normal = std::nullopt);

// The unit square in z = 0 as two triangles (vertices only, no other arrays).
TriangleMesh unit_square_mesh();

// n points uniform in [-extent, extent]^3 shifted by `offset` along every axis; when nan_every
// is nonzero, the y of every point i with i % nan_every == 5 is NaN.
std::vector<Eigen::Vector3f> uniform_points(std::size_t n, std::uint32_t seed, float extent,
                                            float offset = 0, std::size_t nan_every = 0);

// n points uniform in [-1, 1]^3, or with `on_grid` on the 0.25 lattice in [-1, 1]^3 (many
// exactly tied distances).
std::vector<Eigen::Vector3f> random_points(std::size_t n, std::uint32_t seed, bool on_grid);

}  // namespace cloudforge::test
