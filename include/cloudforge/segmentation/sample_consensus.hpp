#pragma once
// Sample consensus model fitting: one engine for RANSAC, MSAC, MLESAC and LO-RANSAC over eight
// models (planes, constrained planes, lines, 3D circles, spheres, cylinders, cones), with an
// adaptive iteration count, parallel hypothesis scoring that gives the same model, bit for bit,
// whatever the thread count, a least-squares refit on the inliers, and multi-model extraction.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/named_values.hpp"
#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"

namespace cloudforge {

// The model and its coefficient layout (SacResult::coefficients), as PCL's SACMODEL_* lay them.
enum class SacModel {
  Plane,               // [nx ny nz d]: n . x + d = 0, |n| = 1
  PerpendicularPlane,  // as Plane; n within max_axis_angle_deg of `axis` (plane across the axis)
  ParallelPlane,       // as Plane; n within max_axis_angle_deg of 90 degrees to `axis`
  Line,                // [px py pz dx dy dz]: a point and the unit direction
  Circle3D,            // [cx cy cz r nx ny nz]: centre, radius (m), unit normal of its plane
  Sphere,              // [cx cy cz r]: centre, radius (m)
  Cylinder,            // [px py pz dx dy dz r]: point on the axis, unit axis, radius (m)
  Cone,                // [ax ay az dx dy dz angle]: apex, unit axis into the cone, half-angle (rad)
};
inline constexpr NamedValue<SacModel> kSacModelNames[] = {
    {SacModel::Plane, "plane"},
    {SacModel::PerpendicularPlane, "perpendicular_plane"},
    {SacModel::ParallelPlane, "parallel_plane"},
    {SacModel::Line, "line"},
    {SacModel::Circle3D, "circle3d"},
    {SacModel::Sphere, "sphere"},
    {SacModel::Cylinder, "cylinder"},
    {SacModel::Cone, "cone"}};

enum class SacMethod {
  Ransac,    // most inliers (Fischler and Bolles 1981)
  Msac,      // least sum of min(d^2, t^2) (Torr and Zisserman 2000)
  Mlesac,    // greatest likelihood of a Gaussian-inlier, uniform-outlier mixture (EM per draw)
  LoRansac,  // RANSAC plus local optimisation of each new best (Chum, Matas, Kittler 2003)
};
inline constexpr NamedValue<SacMethod> kSacMethodNames[] = {{SacMethod::Ransac, "ransac"},
                                                            {SacMethod::Msac, "msac"},
                                                            {SacMethod::Mlesac, "mlesac"},
                                                            {SacMethod::LoRansac, "lo_ransac"}};

struct SacOptions {
  SacModel model = SacModel::Plane;
  SacMethod method = SacMethod::Ransac;
  double distance_threshold = 0.01;   // metres (or the blended distance below); finite, > 0
  std::size_t max_iterations = 1000;  // hypotheses scored at most (> 0)
  double confidence = 0.99;  // (0, 1): stop once an all-inlier sample was drawn this likely
  std::uint64_t seed = 1;    // the same seed gives the same model, whatever the thread count
  // Perpendicular / parallel planes: the axis (unitless, normalised here) and the tolerance
  // (degrees, (0, 90]).
  Eigen::Vector3f axis = Eigen::Vector3f::UnitZ();
  double max_axis_angle_deg = 5.0;
  // Blend cloud.normals into the distance of planes, spheres, cylinders and cones (PCL's
  // SACMODEL_NORMAL_*): w * angle(normal, model normal) (radians) + (1 - w) * distance. Needs
  // normals; Cylinder and Cone need them anyway (their samples use them), blended or not.
  bool use_normals = false;
  double normal_distance_weight = 0.1;  // w, unitless, [0, 1]
  double min_radius = 0;                // metres; circles, spheres, cylinders outside are rejected
  double max_radius = std::numeric_limits<double>::infinity();  // metres, > min_radius
  double min_half_angle_deg = 0;   // degrees; cones outside [min, max] are rejected
  double max_half_angle_deg = 90;  // degrees, (min_half_angle_deg, 90]
  std::size_t lo_iterations = 10;  // LoRansac: inner draws per local optimisation, [1, 10000]
  bool refine = true;              // least-squares refit on the inliers, then a last inlier recount
};

struct SacResult {
  SacModel model = SacModel::Plane;
  std::vector<double> coefficients;  // the model's layout (SacModel); empty when none was found
  std::vector<std::size_t> inliers;  // indices into the cloud, ascending
  std::size_t inlier_count = 0;
  std::size_t iterations = 0;  // hypotheses scored (degenerate draws not counted)
  bool converged = false;      // the confidence was met before max_iterations
  std::string note;            // why no model was found (empty when one was)
};

// The best model of options.model in the cloud's finite points (NaN points are never inliers).
// Inliers: points whose distance to the model is <= distance_threshold. Hypotheses are drawn in
// batches from a generator seeded by options.seed in a fixed order and scored in parallel over
// point blocks; ties go to the earlier draw, so the result is the same for any thread count.
// Throws InvalidArgument naming the option for bad options, an empty cloud, fewer finite points
// than the model's sample, or a Cylinder / Cone without normals; Cancelled. A model that cannot
// be found (every sample degenerate, or none within the constraints) is a result with zero
// inliers and a note. O(iterations * n).
SacResult estimate_sample_consensus(const PointCloud& cloud, const SacOptions& options = {},
                                    const Progress& progress = {});

// The same on the points `indices` of the cloud only (out-of-range indices: InvalidArgument).
SacResult estimate_sample_consensus_on(const PointCloud& cloud,
                                       std::span<const std::size_t> indices,
                                       const SacOptions& options = {},
                                       const Progress& progress = {});

struct MultiModelOptions {
  SacOptions sac;                 // each model's search (the k-th uses seed + k)
  std::size_t min_inliers = 100;  // stop when the best model left has fewer inliers (> 0)
  std::size_t max_models = 10;    // models at most (> 0)
};

struct MultiModelResult {
  std::vector<SacResult> models;       // in the order found; each one's inliers are its own
  std::vector<std::size_t> remaining;  // finite points in no model, ascending
};

// Repeated extraction: fit, remove the inliers, fit again on the rest, until max_models, or the
// best model left has fewer than min_inliers inliers (it is not returned), or too few points are
// left. Deterministic; throws as estimate_sample_consensus (and for bad min_inliers/max_models).
MultiModelResult extract_models(const PointCloud& cloud, const MultiModelOptions& options = {},
                                const Progress& progress = {});

}  // namespace cloudforge
