#pragma once
// A bounding volume hierarchy over a mesh's triangles: nearest ray hits (for virtual scanners)
// and closest surface points (for point-to-mesh distances). Build once, query many times;
// queries are const and thread-safe.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge {

struct RayHit {
  double t = 0;                // hit point = origin + t * direction (direction's length units)
  std::uint32_t triangle = 0;  // index into mesh.triangles
  // Unit face normal from the winding ((b - a) x (c - a): outward for a counter-clockwise mesh),
  // never flipped towards the ray: a ray that hits a back face sees normal . direction > 0.
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  // Barycentric weights of the triangle's corners 1 and 2 (corner 0 has 1 - u - v).
  double u = 0, v = 0;
};

struct ClosestPoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // on the surface
  std::uint32_t triangle = 0;                       // index into mesh.triangles
  double squared_distance = 0;                      // |query - point|^2
};

class TriangleBvh {
 public:
  // Copies the mesh's triangles (in double), so the mesh need not outlive the tree. Degenerate
  // triangles (zero area, or a non-finite corner) are skipped. Throws InvalidArgument for a
  // triangle index out of range or a mesh without a usable triangle. Deterministic binned-SAH
  // build, O(n log n).
  explicit TriangleBvh(const TriangleMesh& mesh);
  ~TriangleBvh();
  TriangleBvh(TriangleBvh&&) noexcept;
  TriangleBvh& operator=(TriangleBvh&&) noexcept;

  // The nearest hit with 0 < t <= t_max (Moller-Trumbore in double, edges inclusive), or nullopt.
  // `direction` need not be unit length. Equal t: the lower triangle index wins, so the answer
  // does not depend on the tree. Throws InvalidArgument for a non-finite origin or direction or a
  // zero direction. O(log n) typical.
  std::optional<RayHit> intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                  double t_max = std::numeric_limits<double>::infinity()) const;

  // The surface point nearest to `p` (exact point-triangle closest point: face, edge or vertex
  // region). Equal distances: the lower triangle index wins. Throws InvalidArgument for a
  // non-finite `p`. O(log n) typical.
  ClosestPoint closest_point(const Eigen::Vector3d& p) const;

  // Number of triangles indexed (the mesh's, less the degenerate ones).
  std::size_t size() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The point of triangle (a, b, c) nearest to p (a degenerate triangle gives its nearest edge
// point). Exposed for tests and for callers with single triangles.
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c);

}  // namespace cloudforge
