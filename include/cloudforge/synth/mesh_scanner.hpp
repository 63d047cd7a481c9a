#pragma once
// The virtual range scanner of range_scanner.hpp pointed at a triangle mesh instead of the
// built-in scene: organized, noisy, partial scans of a real model with a known pose, the ground
// truth for registration and reconstruction.
#include <cstddef>
#include <vector>

#include <Eigen/Geometry>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/triangle_mesh.hpp"
#include "cloudforge/search/triangle_bvh.hpp"
#include "cloudforge/synth/range_scanner.hpp"

namespace cloudforge {

// An organized scan of `mesh` in world (mesh) coordinates, with scan_sample_scene's conventions:
// width x height points, pixel (u, v) at index v * width + u, NaN where the ray hits nothing
// within max_range; Gaussian noise (noise_sigma) along the ray, drawn per pixel from (seed,
// pixel) so the scan is the same whatever the thread count; sensor_pose = sensor_to_world.
// - normals: the true unit normal of the triangle hit, from its winding (outward for a
//   counter-clockwise mesh; a back face seen through a hole keeps its outward normal); NaN on
//   misses.
// - intensity: as scan_sample_scene (incidence angle and range); 0 on misses.
// - colors: only when the mesh has vertex_colors, interpolated at the hit (black on misses).
// - extra "triangle" (int32): the index in mesh.triangles of the triangle hit, -1 on misses.
// Throws InvalidArgument for bad options (as scan_sample_scene, and max_range must be > 0) and
// for meshes TriangleBvh refuses. Builds a TriangleBvh, then O(width * height * log triangles),
// parallel over rows.
PointCloud scan_mesh(const TriangleMesh& mesh, const RangeScanOptions& options);
// The same with a tree already built from `mesh` (many scans of one mesh build it once).
PointCloud scan_mesh(const TriangleMesh& mesh, const TriangleBvh& bvh,
                     const RangeScanOptions& options);

// `count` sensor poses on a circle around the centre of `box`, each looking at the centre
// (look_at with `up`): at distance_factor times the box's half diagonal from the centre (at 2
// the box's bounding sphere spans 60 degrees of the view), `elevation_deg` above the plane through
// the centre perpendicular to `up` (in (-90, 90)), at azimuths start_azimuth_deg + i * 360 / count
// degrees, counter-clockwise seen from `up`. Azimuth 0 is world +x made perpendicular to `up` (+y
// when `up` is within 26 degrees of the x axis): for up = +z, azimuth 0 is on +x and 90 on +y.
// Throws InvalidArgument for an empty or zero-size box, a factor not > 0, a zero `up` or
// non-finite values. Deterministic; O(count).
std::vector<Eigen::Isometry3d> orbit_viewpoints(
    const Eigen::AlignedBox3d& box, std::size_t count, double distance_factor, double elevation_deg,
    double start_azimuth_deg, const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

}  // namespace cloudforge
