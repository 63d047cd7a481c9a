// Feature stages: each adapts one function of features/ (the algorithms stay free of JSON).
#include <numbers>

#include "cloudforge/features/boundary.hpp"
#include "cloudforge/features/fpfh.hpp"
#include "cloudforge/features/integral_normals.hpp"
#include "cloudforge/features/normals.hpp"
#include "cloudforge/features/pfh.hpp"
#include "cloudforge/features/principal_curvatures.hpp"
#include "cloudforge/pipeline/registry.hpp"
#include "pipeline/stage_helpers.hpp"

namespace cloudforge::pipeline {
namespace {

using namespace stage_helpers;

// The k / radius pair every neighbourhood-based stage takes (at least one must be set).
std::vector<ParamSpec> neighborhood_params(long long k, double radius) {
  return {at_least(integer_param("k", k, "points",
                                 "Nearest neighbours used, the point included (0: no count limit)"),
                   0),
          at_least(number_param("radius", radius, "m",
                                "Neighbours within this distance (0: no distance limit); with k: "
                                "the k nearest within it"),
                   0)};
}

Neighborhood neighborhood(const ParamValues& p) {
  return Neighborhood{count(p, "k"), static_cast<float>(p.number("radius"))};
}

std::vector<ParamSpec> concat(std::vector<ParamSpec> a, std::vector<ParamSpec> b) {
  for (auto& x : b) a.push_back(std::move(x));
  return a;
}

NormalOptions normal_options(const ParamValues& p) {
  NormalOptions o{.neighborhood = neighborhood(p)};
  const std::string orient = p.text("orient");
  o.orient = orient == "none"        ? NormalOrientation::None
             : orient == "direction" ? NormalOrientation::TowardDirection
             : orient == "mst"       ? NormalOrientation::MinimumSpanningTree
                                     : NormalOrientation::TowardViewpoint;
  if (!p.flag("use_sensor_pose")) o.viewpoint = vec3(p, "viewpoint");
  o.direction = vec3(p, "direction");
  o.mst_k = count(p, "mst_k");
  o.refine_iterations = count(p, "refine_iterations");
  return o;
}

void add_normals(StageRegistry& r) {
  r.add(on_mesh_vertices_too(cloud_feature(
      "features.normals",
      "PCA normals and curvature (surface variation) from k-nearest / radius neighbourhoods",
      concat(neighborhood_params(30, 0),
             {choice_param(
                  "orient", "viewpoint", {"viewpoint", "direction", "mst", "none"},
                  "viewpoint: face the viewpoint; direction: n . direction >= 0; mst: "
                  "consistent over each surface, outward on closed shapes; none: as computed"),
              bool_param("use_sensor_pose", true, "Use the cloud's sensor pose as the viewpoint"),
              vector3_param("viewpoint", {0, 0, 0}, "m", "Viewpoint when use_sensor_pose is false"),
              vector3_param("direction", {0, 0, 1}, "",
                            "Direction normals face with orient=direction"),
              at_least(integer_param("mst_k", 10, "points",
                                     "Neighbours per point in the orientation graph (orient=mst)"),
                       1),
              at_least(integer_param("refine_iterations", 0, "",
                                     "Robust re-fits that down-weight neighbours across creases "
                                     "(0 = plain PCA; 5 for sharp-edged CAD-like shapes; a "
                                     "little noisier on smooth surfaces)"),
                       0)}),
      {"normals", "curvature"}, [](PointCloud& c, const ParamValues& p, StageContext& ctx) {
        const NormalsResult res = cloudforge::add_normals(c, normal_options(p), ctx.progress);
        if (res.degenerate > 0 && ctx.warn) {
          ctx.warn(std::to_string(res.degenerate) +
                   " points have too few or degenerate neighbours: NaN normals");
        }
      })));
  r.add(cloud_feature("features.curvature",
                      "Curvature (surface variation l0 / (l0 + l1 + l2)) only; normals untouched",
                      neighborhood_params(30, 0), {"curvature"},
                      [](PointCloud& c, const ParamValues& p, StageContext& ctx) {
                        add_curvature(c, {.neighborhood = neighborhood(p)}, ctx.progress);
                      }));
  r.add(cloud_feature(
      "features.integral_normals",
      "Normals of an organized cloud from integral images, not smeared across depth edges",
      {choice_param(
           "method", "covariance",
           {"covariance", "average_3d_gradient", "average_depth_change", "simple_3d_gradient"},
           "covariance: window PCA (also curvature); the others: faster tangent estimates"),
       with_range(number_param("smoothing_size", 10, "px", "Half width of the averaging window"), 1,
                  false, 1000, false),
       bool_param("depth_dependent_smoothing", false,
                  "Grow the window with depth (half width * z / depth_reference)"),
       with_range(
           number_param("depth_reference", 1, "m", "Depth at which the window is smoothing_size"),
           0, true, std::nullopt, false),
       with_range(number_param("max_depth_change_factor", 0.02, "",
                               "Neighbours whose depths differ by more than this times the depth "
                               "are across an edge (if the next pair out does too; else noise)"),
                  0, true, std::nullopt, false),
       bool_param("use_sensor_pose", true, "Normals face the cloud's sensor pose"),
       vector3_param("viewpoint", {0, 0, 0}, "m", "Viewpoint when use_sensor_pose is false")},
      {"normals", "curvature"}, [](PointCloud& c, const ParamValues& p, StageContext& ctx) {
        const std::string m = p.text("method");
        IntegralNormalOptions o{
            .method = m == "average_3d_gradient"    ? IntegralNormalMethod::Average3DGradient
                      : m == "average_depth_change" ? IntegralNormalMethod::AverageDepthChange
                      : m == "simple_3d_gradient"   ? IntegralNormalMethod::Simple3DGradient
                                                    : IntegralNormalMethod::CovarianceMatrix,
            .smoothing_size = static_cast<float>(p.number("smoothing_size")),
            .depth_dependent_smoothing = p.flag("depth_dependent_smoothing"),
            .depth_reference = static_cast<float>(p.number("depth_reference")),
            .max_depth_change_factor = static_cast<float>(p.number("max_depth_change_factor"))};
        if (!p.flag("use_sensor_pose")) o.viewpoint = vec3(p, "viewpoint");
        add_integral_normals(c, o, ctx.progress);
      }));
}

void add_descriptors(StageRegistry& r) {
  r.add(cloud_feature("features.fpfh",
                      "FPFH descriptors (33 bins, as PCL's FPFHEstimation); needs normals",
                      neighborhood_params(0, 0.05), {"fpfh"},
                      [](PointCloud& c, const ParamValues& p, StageContext& ctx) {
                        add_fpfh(c, {.neighborhood = neighborhood(p)}, ctx.progress);
                      }));
  r.add(cloud_feature(
      "features.pfh",
      "PFH descriptors (125 bins, as PCL's PFHEstimation); needs normals; O(k^2) per point",
      neighborhood_params(0, 0.05), {"pfh"},
      [](PointCloud& c, const ParamValues& p, StageContext& ctx) {
        add_pfh(c, {.neighborhood = neighborhood(p)}, ctx.progress);
      }));
  r.add(cloud_feature(
      "features.boundary",
      "Boundary points by the angle criterion (as PCL's BoundaryEstimation); needs normals",
      concat(
          neighborhood_params(30, 0),
          {with_range(
              number_param("angle_threshold", std::numbers::pi / 2, "rad",
                           "A largest gap between neighbour directions above this marks a border"),
              0, true, 2 * std::numbers::pi, true)}),
      {"boundary"}, [](PointCloud& c, const ParamValues& p, StageContext& ctx) {
        add_boundary(
            c, {.neighborhood = neighborhood(p), .angle_threshold = p.number("angle_threshold")},
            ctx.progress);
      }));
  r.add(cloud_feature(
      "features.principal_curvatures",
      "Principal curvatures k1 >= k2 (1/m) and the direction of k1; needs (outward) normals",
      neighborhood_params(30, 0), {"k1", "k2", "k1_direction"},
      [](PointCloud& c, const ParamValues& p, StageContext& ctx) {
        add_principal_curvatures(c, {.neighborhood = neighborhood(p)}, ctx.progress);
      }));
}

}  // namespace

void register_feature_stages(StageRegistry& r) {
  add_normals(r);
  add_descriptors(r);
}

}  // namespace cloudforge::pipeline
