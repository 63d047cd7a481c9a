#pragma once
// PCA surface normals and curvature (surface variation) of unorganized clouds, with orientation
// toward a viewpoint, toward a direction, or consistently along a minimum spanning tree.
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/named_values.hpp"
#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/search/neighborhood.hpp"

namespace cloudforge {

enum class NormalOrientation {
  None,                 // the eigenvector's sign as computed (arbitrary)
  TowardViewpoint,      // n . (viewpoint - p) >= 0 (PCL's rule)
  TowardDirection,      // n . direction >= 0
  MinimumSpanningTree,  // consistent over each connected surface (Open3D's tangent-plane MST)
};
inline constexpr NamedValue<NormalOrientation> kNormalOrientationNames[] = {
    {NormalOrientation::TowardViewpoint, "viewpoint"},
    {NormalOrientation::TowardDirection, "direction"},
    {NormalOrientation::MinimumSpanningTree, "mst"},
    {NormalOrientation::None, "none"}};

struct NormalOptions {
  Neighborhood neighborhood = Neighborhood::knn(30);  // points used per fit (the point included)
  NormalOrientation orient = NormalOrientation::TowardViewpoint;
  std::optional<Eigen::Vector3f> viewpoint;  // metres; default: cloud.sensor_pose translation
  Eigen::Vector3f direction = Eigen::Vector3f::UnitZ();  // unitless; for TowardDirection
  std::size_t mst_k = 10;  // neighbours per point in the MST orientation graph
  // Robust re-fits after the PCA fit (0 = off): each re-weights the neighbours by their distance
  // to the current plane through the point (Cauchy weights, scale = the median distance) and fits
  // again, so neighbours across a crease stop pulling the normal off the point's own face.
  std::size_t refine_iterations = 0;
};

struct NormalsResult {
  std::vector<Eigen::Vector3f> normals;  // unit length, or NaN where no plane could be fitted
  std::vector<float> curvature;  // lambda0 / (lambda0 + lambda1 + lambda2) in [0, 1/3], or NaN
  std::size_t invalid = 0;       // points whose normal is NaN (the two counts below together)
  std::size_t non_finite = 0;    // points that are themselves NaN / infinite
  std::size_t degenerate = 0;    // finite points with < 3 neighbours, collinear or coincident ones
};

// PCA normal of every point: the eigenvector of the smallest eigenvalue of the neighbourhood's
// covariance (double, around its centroid). Deterministic for any thread count. Cost: one tree
// build plus n neighbourhood searches; memory O(n) beyond the result (searches go in blocks), plus
// O(n * mst_k) for MST orientation. Throws InvalidArgument for a bad neighbourhood or mst_k < 1,
// Cancelled when progress.cancel is raised.
NormalsResult estimate_normals(const PointCloud& cloud, const NormalOptions& options = {},
                               const Progress& progress = {});

// estimate_normals, stored: the normals in cloud.normals, the curvature as the extra field
// "curvature" (float32). Returns the result, its normals moved into the cloud (curvature kept).
NormalsResult add_normals(PointCloud& cloud, const NormalOptions& options = {},
                          const Progress& progress = {});

// The curvature of estimate_normals alone, stored as the extra field "curvature" (float32);
// cloud.normals is left untouched. options.orient is ignored (orienting never changes the
// curvature, so it is skipped). Returns the result (normals and curvature kept).
NormalsResult add_curvature(PointCloud& cloud, const NormalOptions& options = {},
                            const Progress& progress = {});

// Flips each normal so that n . (viewpoint - p) >= 0. NaN normals stay NaN. O(n), parallel.
void orient_normals_toward_viewpoint(std::span<const Eigen::Vector3f> points,
                                     std::span<Eigen::Vector3f> normals,
                                     const Eigen::Vector3f& viewpoint);
// Flips each normal so that n . direction >= 0. O(n), parallel.
void orient_normals_toward_direction(std::span<Eigen::Vector3f> normals,
                                     const Eigen::Vector3f& direction);
// Consistent orientation: Kruskal's minimum spanning tree of the symmetric k-nearest-neighbour
// graph with weights 1 - |n_i . n_j|, then a walk from a seed per connected component flipping
// each normal to agree with its tree parent. Seed rule: the component's point with the largest z
// (ties: lowest index) gets n.z >= 0, so closed shapes come out with outward normals. Points with
// NaN coordinates or normals are left alone. Memory about 12 * n * k bytes (5M points, k 10:
// ~0.6 GB); time O(n k log(n k)). Deterministic. Throws InvalidArgument when k < 1.
void orient_normals_mst(std::span<const Eigen::Vector3f> points, std::span<Eigen::Vector3f> normals,
                        std::size_t k = 10, const Progress& progress = {});

}  // namespace cloudforge
