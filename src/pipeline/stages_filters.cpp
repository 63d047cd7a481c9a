// Filter stages: each declares its parameters on the options struct of one filters/ function and
// runs that function on the filled struct (the algorithms stay free of JSON).
#include "cloudforge/filters/adaptive_octree.hpp"
#include "cloudforge/filters/crop.hpp"
#include "cloudforge/filters/organized_depth.hpp"
#include "cloudforge/filters/outliers.hpp"
#include "cloudforge/filters/pass_through.hpp"
#include "cloudforge/filters/sampling.hpp"
#include "cloudforge/filters/voxel_grid.hpp"
#include "cloudforge/pipeline/registry.hpp"
#include "pipeline/stage_helpers.hpp"

namespace cloudforge::pipeline {
namespace {

using detail::cloud_filter;

// The two switches every selection filter shares, on whichever options struct has them.
template <class Options, class Owner>
void add_negative_and_layout(StageParams<Options>& p, bool Owner::*negative,
                             bool Owner::*keep_organized, const std::string& negative_help) {
  p.add("negative", negative, "", negative_help);
  p.add("keep_organized", keep_organized, "",
        "Keep the input's organized layout; points not kept become NaN");
}

// The problem when a range's `low` end lies above its `high` end (none when it does not).
std::vector<ParamProblem> in_order(double low, double high, const std::string& low_name,
                                   const std::string& high_name) {
  if (low <= high) return {};
  return {{low_name, low_name + " must be <= " + high_name, {high_name}}};
}

// fill_holes takes its intrinsics as four numbers (0: estimate them from the cloud).
struct FillHolesStageOptions : FillDepthHolesOptions {
  double fx = 0, fy = 0, cx = 0, cy = 0;  // pixels
};

// Each criterion scores on its own scale: tau must lie inside it.
std::vector<ParamProblem> tau_fits(const AdaptiveOctreeOptions& o) {
  if (o.criterion == AdaptiveCriterion::Complexity && !(o.tau > 1)) {
    return {
        {"tau", "must be > 1 for criterion complexity (a planar cell scores 1)", {"criterion"}}};
  }
  if (o.criterion == AdaptiveCriterion::SurfaceVariation && !(o.tau > 0 && o.tau < 1.0 / 3)) {
    return {{"tau", "must be in (0, 1/3) for criterion surface_variation", {"criterion"}}};
  }
  return {};
}

void add_downsampling(StageRegistry& r) {
  StageParams<VoxelGridOptions> voxel;
  voxel.add("voxel_size", &VoxelGridOptions::voxel_size, "m", "Edge of a cubic voxel").above(0);
  voxel.add("mode", &VoxelGridOptions::mode, kVoxelModeNames,
            "centroid: attributes averaged; nearest: the real point nearest the centroid");
  voxel
      .add("min_points", &VoxelGridOptions::min_points_per_voxel, "points",
           "Voxels with fewer points give nothing")
      .at_least(1);
  r.add(
      cloud_filter("filters.voxel",
                   "Voxel grid downsampling: one point (centroid or nearest real point) per voxel",
                   voxel, [](const PointCloud& c, const VoxelGridOptions& o, StageContext&) {
                     return voxel_downsample(c, o);
                   }));

  StageParams<UniformSamplingOptions> uniform;
  uniform.add("voxel_size", &UniformSamplingOptions::voxel_size, "m", "Edge of a cubic voxel")
      .above(0);
  r.add(cloud_filter("filters.uniform", "Uniform sampling: the point nearest each voxel's centre",
                     uniform,
                     [](const PointCloud& c, const UniformSamplingOptions& o, StageContext&) {
                       return uniform_sample(c, o);
                     }));

  StageParams<RandomSamplingOptions> random;
  random.add("count", &RandomSamplingOptions::count, "points", "Points to keep");
  random.add("seed", &RandomSamplingOptions::seed, "", "Random seed");
  r.add(cloud_filter("filters.random",
                     "Random sampling without replacement (seeded, original order kept)", random,
                     [](const PointCloud& c, const RandomSamplingOptions& o, StageContext&) {
                       return random_sample(c, o);
                     }));

  StageParams<FarthestPointOptions> farthest;
  farthest.add("count", &FarthestPointOptions::count, "points", "Points to keep");
  farthest.add("start_index", &FarthestPointOptions::start_index, "",
               "Index of the first point chosen (-1: the first finite point)");
  r.add(cloud_filter("filters.farthest",
                     "Farthest point sampling: each point the farthest from those chosen", farthest,
                     [](const PointCloud& c, const FarthestPointOptions& o, StageContext& ctx) {
                       return farthest_point_sample(c, o, ctx.progress);
                     }));

  StageParams<EveryNthOptions> nth;
  nth.add("n", &EveryNthOptions::n, "", "Keep one point in n").at_least(1);
  nth.add("offset", &EveryNthOptions::offset, "", "First index kept");
  r.add(cloud_filter("filters.every_nth", "Keep every n-th point", nth,
                     [](const PointCloud& c, const EveryNthOptions& o, StageContext&) {
                       return every_nth(c, o);
                     }));

  using Adaptive = AdaptiveOctreeOptions;
  StageParams<Adaptive> adaptive;
  adaptive.add("criterion", &Adaptive::criterion, kAdaptiveCriterionNames,
               "complexity: l3/(l2-l1); surface_variation: l1/(l1+l2+l3)");
  adaptive.add("tau", &Adaptive::tau, "", "A cell scoring above tau is split");
  adaptive.add("min_cell_size", &Adaptive::min_cell_size, "m", "Cells this small are never split")
      .above(0);
  adaptive
      .add("max_cell_size", &Adaptive::max_cell_size, "m",
           "Larger cells are always split (0: no limit)")
      .at_least(0);
  adaptive
      .add("min_points", &Adaptive::min_points, "points", "Cells with fewer points are never split")
      .at_least(1);
  r.add(cloud_filter(
      "filters.adaptive_octree",
      "Adaptive octree sampling: split cells while their PCA complexity exceeds "
      "tau; one centroid per leaf",
      adaptive,
      [](const PointCloud& c, const Adaptive& o, StageContext&) {
        return adaptive_octree_sample(c, o);
      },
      [](const Adaptive& o) { return tau_fits(o); }));
}

void add_selection(StageRegistry& r) {
  StageParams<PassThroughOptions> pass;
  pass.add("field", &PassThroughOptions::field, "",
           "x y z normal_x normal_y normal_z intensity r g b, or an extra field");
  pass.add("component", &PassThroughOptions::component, "",
           "Value index within a multi-valued field");
  pass.add("min", &PassThroughOptions::min, "", "Lowest value kept (field units)");
  pass.add("max", &PassThroughOptions::max, "", "Highest value kept (field units)");
  add_negative_and_layout(pass, &PassThroughOptions::negative, &PassThroughOptions::keep_organized,
                          "Keep the points outside [min, max] instead");
  r.add(cloud_filter(
      "filters.pass_through", "Keep points whose field value lies in [min, max]", pass,
      [](const PointCloud& c, const PassThroughOptions& o, StageContext&) {
        return pass_through(c, o);
      },
      [](const PassThroughOptions& o) { return in_order(o.min, o.max, "min", "max"); }));

  StageParams<CropBoxOptions> box;
  box.add("min", &CropBoxOptions::min, "m", "Box corner in the box frame");
  box.add("max", &CropBoxOptions::max, "m", "Box corner in the box frame");
  box.add("pose", &CropBoxOptions::pose, "",
          "Box frame to cloud frame, row-major 4x4 rigid transform");
  add_negative_and_layout(box, &CropBoxOptions::negative, &CropBoxOptions::keep_organized,
                          "Keep the points outside the box instead");
  r.add(cloud_filter(
      "filters.crop", "Keep points inside an (optionally oriented) box", box,
      [](const PointCloud& c, const CropBoxOptions& o, StageContext&) { return crop_box(c, o); },
      [](const CropBoxOptions& o) {
        std::vector<ParamProblem> out;
        if ((o.min.array() > o.max.array()).any()) {
          out.push_back({"min", "min must be <= max on every axis", {"max"}});
        }
        return out;
      }));

  StageParams<CropPrismOptions> prism;
  prism.add("polygon", &CropPrismOptions::polygon, "m",
            "Polygon vertices in order, roughly coplanar; its normal by the right-hand rule "
            "(counter-clockwise seen from where it points)");
  prism.add("height_min", &CropPrismOptions::height_min, "m",
            "Lowest signed height above the polygon's plane kept");
  prism.add("height_max", &CropPrismOptions::height_max, "m",
            "Highest signed height above the polygon's plane kept");
  add_negative_and_layout(prism, &CropPrismOptions::negative, &CropPrismOptions::keep_organized,
                          "Keep the points outside the prism instead");
  r.add(cloud_filter(
      "filters.crop_prism",
      "Keep points inside a prism: a polygon extruded along its normal between two heights", prism,
      [](const PointCloud& c, const CropPrismOptions& o, StageContext&) {
        return crop_prism(c, o);
      },
      [](const CropPrismOptions& o) {
        return in_order(o.height_min, o.height_max, "height_min", "height_max");
      }));

  using Statistical = StatisticalOutlierOptions;
  StageParams<Statistical> stat;
  stat.add("k", &Statistical::k, "points", "Neighbours averaged").at_least(1);
  stat.add("std_ratio", &Statistical::std_ratio, "", "Outlier above mean + std_ratio * stddev");
  stat.add("return_removed", &Statistical::return_removed, "", "Output the outliers instead");
  stat.add("keep_organized", &Statistical::keep_organized, "",
           "Keep the input's organized layout; points not kept become NaN");
  r.add(cloud_filter(
      "filters.statistical_outlier",
      "Remove points whose mean distance to their k neighbours is unusually large (as PCL)", stat,
      [](const PointCloud& c, const Statistical& o, StageContext& ctx) {
        return statistical_outlier_removal(c, o, ctx.progress);
      }));

  StageParams<RadiusOutlierOptions> radius;
  radius.add("radius", &RadiusOutlierOptions::radius, "m", "Neighbourhood radius").above(0);
  radius.add("min_neighbors", &RadiusOutlierOptions::min_neighbors, "points",
             "Other points needed within radius");
  radius.add("return_removed", &RadiusOutlierOptions::return_removed, "",
             "Output the outliers instead");
  radius.add("keep_organized", &RadiusOutlierOptions::keep_organized, "",
             "Keep the input's organized layout; points not kept become NaN");
  r.add(cloud_filter("filters.radius_outlier",
                     "Remove points with fewer than min_neighbors others within radius", radius,
                     [](const PointCloud& c, const RadiusOutlierOptions& o, StageContext& ctx) {
                       return radius_outlier_removal(c, o, ctx.progress);
                     }));
}

// An odd window, or 0 where 0 means "from the sigma".
std::vector<ParamProblem> odd_window(std::size_t window, bool zero_allowed) {
  if (window % 2 == 1 || (zero_allowed && window == 0)) return {};
  return {{"window", zero_allowed ? "must be odd (or 0)" : "must be odd"}};
}

void add_depth(StageRegistry& r) {
  StageParams<MedianDepthOptions> median;
  median.add("window", &MedianDepthOptions::window, "px", "Odd window size").in(1, kMaxDepthWindow);
  median
      .add("max_depth_change", &MedianDepthOptions::max_depth_change, "m",
           "Only depths this close to the centre's count (0: all)")
      .at_least(0);
  r.add(cloud_filter(
      "filters.median_depth", "Median filter on the depth of an organized cloud (stays organized)",
      median,
      [](const PointCloud& c, const MedianDepthOptions& o, StageContext&) {
        return median_filter_depth(c, o);
      },
      [](const MedianDepthOptions& o) { return odd_window(o.window, false); }));

  StageParams<BilateralDepthOptions> bilateral;
  bilateral
      .add("sigma_spatial", &BilateralDepthOptions::sigma_spatial, "px",
           "Gaussian width over pixels")
      .above(0)
      .at_most(kMaxDepthWindow / 4);
  bilateral
      .add("sigma_depth", &BilateralDepthOptions::sigma_depth, "m",
           "Gaussian width over depth differences")
      .above(0);
  bilateral
      .add("window", &BilateralDepthOptions::window, "px",
           "Odd window size (0: from sigma_spatial)")
      .at_most(kMaxDepthWindow);
  r.add(cloud_filter(
      "filters.bilateral_depth",
      "Bilateral filter on the depth of an organized cloud (stays organized)", bilateral,
      [](const PointCloud& c, const BilateralDepthOptions& o, StageContext&) {
        return bilateral_filter_depth(c, o);
      },
      [](const BilateralDepthOptions& o) { return odd_window(o.window, true); }));

  using Fill = FillHolesStageOptions;
  StageParams<Fill> fill;
  fill.add("max_iterations", &Fill::max_iterations, "", "Growth steps (0: no limit)");
  fill.add("max_hole_size", &Fill::max_hole_size, "px", "Larger holes stay empty (0: no limit)");
  fill.add("fx", &Fill::fx, "px", "Focal length x (0: estimate all four from the cloud)")
      .at_least(0);
  fill.add("fy", &Fill::fy, "px", "Focal length y").at_least(0);
  fill.add("cx", &Fill::cx, "px", "Principal point x");
  fill.add("cy", &Fill::cy, "px", "Principal point y");
  fill.add("extrapolate", &Fill::extrapolate, "",
           "Extrapolate inverse depth from the pixel beyond each neighbour (exact on planes, "
           "noisier)");
  r.add(cloud_filter(
      "filters.fill_holes",
      "Fill missing depth of an organized cloud inward from valid neighbours (intrinsics "
      "estimated)",
      fill,
      [](const PointCloud& c, Fill o, StageContext&) {
        if (o.fx > 0 && o.fy > 0)
          o.intrinsics = PinholeIntrinsics{c.width, c.height, o.fx, o.fy, o.cx, o.cy};
        return fill_depth_holes(c, o).cloud;
      },
      [](const Fill& o) {
        std::vector<ParamProblem> out;
        if ((o.fx > 0) != (o.fy > 0)) {
          out.push_back({"fx", "give fx and fy together (or neither)", {"fy"}});
        }
        if (o.fx == 0 && o.fy == 0 && (o.cx != 0 || o.cy != 0)) {
          out.push_back({o.cx != 0 ? "cx" : "cy", "is used only with fx and fy", {}, true});
        }
        return out;
      }));
}

}  // namespace

void register_filter_stages(StageRegistry& r) {
  add_downsampling(r);
  add_selection(r);
  add_depth(r);
}

}  // namespace cloudforge::pipeline
