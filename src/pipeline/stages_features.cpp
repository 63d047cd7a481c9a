// Feature stages: each declares its parameters on the options struct of one features/ function
// and runs that function on the filled struct (the algorithms stay free of JSON).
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

using detail::cloud_feature;
using detail::on_mesh_vertices_too;

// The k / radius pair every neighbourhood-based stage takes, bound to `o.neighborhood`.
template <class Options>
void add_neighborhood(StageParams<Options>& p) {
  p.add_at(
      "k", [](Options& o) -> std::size_t& { return o.neighborhood.k; }, "points",
      "Nearest neighbours used, the point included (0: no count limit)");
  p.add_at(
       "radius", [](Options& o) -> float& { return o.neighborhood.radius; }, "m",
       "Neighbours within this distance (0: no distance limit); with k: the k nearest within it")
      .at_least(0);
}

// A neighbourhood needs a count or a distance limit.
template <class Options>
std::vector<ParamProblem> neighborhood_set(const Options& o) {
  if (o.neighborhood.k > 0 || o.neighborhood.radius > 0) return {};
  return {{"k", "set k or radius (or both): with neither, no neighbour is limited", {"radius"}}};
}

// Options whose normals face the cloud's sensor pose unless a fixed viewpoint is asked for.
template <class Base>
struct WithSensorSwitch : Base {
  bool use_sensor_pose = true;
  Eigen::Vector3f fixed_viewpoint = Eigen::Vector3f::Zero();  // metres

  Base resolved() const {
    Base o = *this;
    if (!use_sensor_pose) o.viewpoint = fixed_viewpoint;
    return o;
  }
};

// A fixed viewpoint given while the sensor pose is used is ignored: say so.
template <class Base>
std::vector<ParamProblem> viewpoint_notes(const WithSensorSwitch<Base>& o) {
  if (!o.use_sensor_pose || o.fixed_viewpoint.isZero()) return {};
  return {
      {"viewpoint", "is ignored while use_sensor_pose is true (set it false to use it)", {}, true}};
}

template <class Base>
void add_sensor_switch(StageParams<WithSensorSwitch<Base>>& p, const std::string& help) {
  p.add("use_sensor_pose", &WithSensorSwitch<Base>::use_sensor_pose, "", help);
  p.add("viewpoint", &WithSensorSwitch<Base>::fixed_viewpoint, "m",
        "Viewpoint when use_sensor_pose is false");
}

void add_normals(StageRegistry& r) {
  using Normals = WithSensorSwitch<NormalOptions>;
  StageParams<Normals> normals;
  add_neighborhood(normals);
  normals.add("orient", &Normals::orient, kNormalOrientationNames,
              "viewpoint: face the viewpoint; direction: n . direction >= 0; mst: consistent over "
              "each surface, outward on closed shapes; none: as computed");
  add_sensor_switch(normals, "Use the cloud's sensor pose as the viewpoint");
  normals.add("direction", &Normals::direction, "", "Direction normals face with orient=direction");
  normals
      .add("mst_k", &Normals::mst_k, "points",
           "Neighbours per point in the orientation graph (orient=mst)")
      .in(1, 1000);
  normals
      .add("refine_iterations", &Normals::refine_iterations, "",
           "Robust re-fits that down-weight neighbours across creases (0 = plain PCA; 5 for "
           "sharp-edged CAD-like shapes; a little noisier on smooth surfaces)")
      .at_most(100);
  r.add(on_mesh_vertices_too(cloud_feature(
      "features.normals",
      "PCA normals and curvature (surface variation) from k-nearest / radius neighbourhoods",
      normals, {"normals", "curvature"},
      [](PointCloud& c, const Normals& o, StageContext& ctx) {
        const NormalsResult res = cloudforge::add_normals(c, o.resolved(), ctx.progress);
        if (res.degenerate > 0) {
          detail::warn(ctx, std::to_string(res.degenerate) +
                                " points have too few or degenerate neighbours: NaN normals");
        }
      },
      [](const Normals& o) {
        std::vector<ParamProblem> out = neighborhood_set(o);
        for (ParamProblem& n : viewpoint_notes(o)) out.push_back(std::move(n));
        const Normals defaults;
        if (o.orient != NormalOrientation::TowardDirection && o.direction != defaults.direction) {
          out.push_back({"direction", "is used only with orient=direction", {}, true});
        }
        if (o.orient != NormalOrientation::MinimumSpanningTree && o.mst_k != defaults.mst_k) {
          out.push_back({"mst_k", "is used only with orient=mst", {}, true});
        }
        return out;
      })));

  // Only the neighbourhood matters: the eigenvalues do not depend on the normals' orientation.
  StageParams<NormalOptions> curvature(NormalOptions{.orient = NormalOrientation::None});
  add_neighborhood(curvature);
  r.add(cloud_feature(
      "features.curvature",
      "Curvature (surface variation l0 / (l0 + l1 + l2)) only; normals untouched", curvature,
      {"curvature"},
      [](PointCloud& c, const NormalOptions& o, StageContext& ctx) {
        add_curvature(c, o, ctx.progress);
      },
      neighborhood_set<NormalOptions>));

  using Integral = WithSensorSwitch<IntegralNormalOptions>;
  StageParams<Integral> integral;
  integral.add("method", &Integral::method, kIntegralNormalMethodNames,
               "covariance: window PCA (also curvature); the others: faster tangent estimates");
  integral
      .add("smoothing_size", &Integral::smoothing_size, "px", "Half width of the averaging window")
      .in(1, 1000);
  integral.add("depth_dependent_smoothing", &Integral::depth_dependent_smoothing, "",
               "Grow the window with depth (half width * z / depth_reference)");
  integral
      .add("depth_reference", &Integral::depth_reference, "m",
           "Depth at which the window is smoothing_size")
      .above(0);
  integral
      .add("max_depth_change_factor", &Integral::max_depth_change_factor, "",
           "Neighbours whose depths differ by more than this times the depth are across an edge "
           "(if the next pair out does too; else noise)")
      .above(0);
  add_sensor_switch(integral, "Normals face the cloud's sensor pose");
  r.add(cloud_feature(
      "features.integral_normals",
      "Normals of an organized cloud from integral images, not smeared across depth edges",
      integral, {"normals", "curvature"},
      [](PointCloud& c, const Integral& o, StageContext& ctx) {
        add_integral_normals(c, o.resolved(), ctx.progress);
      },
      viewpoint_notes<IntegralNormalOptions>));
}

void add_descriptors(StageRegistry& r) {
  StageParams<FpfhOptions> fpfh;
  add_neighborhood(fpfh);
  r.add(cloud_feature(
      "features.fpfh", "FPFH descriptors (33 bins, as PCL's FPFHEstimation); needs normals", fpfh,
      {"fpfh"},
      [](PointCloud& c, const FpfhOptions& o, StageContext& ctx) { add_fpfh(c, o, ctx.progress); },
      neighborhood_set<FpfhOptions>));

  StageParams<PfhOptions> pfh;
  add_neighborhood(pfh);
  r.add(cloud_feature(
      "features.pfh",
      "PFH descriptors (125 bins, as PCL's PFHEstimation); needs normals; O(k^2) per point", pfh,
      {"pfh"},
      [](PointCloud& c, const PfhOptions& o, StageContext& ctx) { add_pfh(c, o, ctx.progress); },
      neighborhood_set<PfhOptions>));

  StageParams<BoundaryOptions> boundary;
  add_neighborhood(boundary);
  boundary
      .add("angle_threshold", &BoundaryOptions::angle_threshold, "rad",
           "A largest gap between neighbour directions above this marks a border")
      .above(0)
      .below(2 * std::numbers::pi);
  r.add(cloud_feature(
      "features.boundary",
      "Boundary points by the angle criterion (as PCL's BoundaryEstimation); needs normals",
      boundary, {"boundary"},
      [](PointCloud& c, const BoundaryOptions& o, StageContext& ctx) {
        add_boundary(c, o, ctx.progress);
      },
      neighborhood_set<BoundaryOptions>));

  StageParams<PrincipalCurvatureOptions> principal;
  add_neighborhood(principal);
  r.add(cloud_feature(
      "features.principal_curvatures",
      "Principal curvatures k1 >= k2 (1/m) and the direction of k1; needs (outward) normals",
      principal, {"k1", "k2", "k1_direction"},
      [](PointCloud& c, const PrincipalCurvatureOptions& o, StageContext& ctx) {
        add_principal_curvatures(c, o, ctx.progress);
      },
      neighborhood_set<PrincipalCurvatureOptions>));
}

}  // namespace

void register_feature_stages(StageRegistry& r) {
  add_normals(r);
  add_descriptors(r);
}

}  // namespace cloudforge::pipeline
