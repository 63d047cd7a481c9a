// Filter stages: each adapts one function of filters/ (the algorithms stay free of JSON).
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

using namespace stage_helpers;

Eigen::Isometry3f pose(const ParamValues& p, const std::string& name) {
  const auto m = p.numbers(name);
  Eigen::Matrix4f mat;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c)
      mat(r, c) = static_cast<float>(m[static_cast<std::size_t>(r * 4 + c)]);
  }
  Eigen::Isometry3f t;
  t.matrix() = mat;
  return t;
}

ParamSpec keep_organized() {
  return bool_param("keep_organized", false,
                    "Keep the input's organized layout; points not kept become NaN");
}

void add_downsampling(StageRegistry& r) {
  r.add(cloud_filter(
      "filters.voxel",
      "Voxel grid downsampling: one point (centroid or nearest real point) per voxel",
      {positive(number_param("voxel_size", 0.01, "m", "Edge of a cubic voxel")),
       choice_param("mode", "centroid", {"centroid", "nearest"},
                    "centroid: attributes averaged; nearest: the real point nearest the centroid"),
       at_least(integer_param("min_points", 1, "points", "Voxels with fewer points give nothing"),
                1)},
      [](const PointCloud& c, const ParamValues& p, StageContext&) {
        return voxel_downsample(c,
                                {.voxel_size = static_cast<float>(p.number("voxel_size")),
                                 .mode = p.text("mode") == "nearest" ? VoxelMode::NearestToCentroid
                                                                     : VoxelMode::Centroid,
                                 .min_points_per_voxel = count(p, "min_points")});
      }));
  r.add(cloud_filter("filters.uniform", "Uniform sampling: the point nearest each voxel's centre",
                     {positive(number_param("voxel_size", 0.01, "m", "Edge of a cubic voxel"))},
                     [](const PointCloud& c, const ParamValues& p, StageContext&) {
                       return uniform_sample(
                           c, {.voxel_size = static_cast<float>(p.number("voxel_size"))});
                     }));
  r.add(cloud_filter(
      "filters.random", "Random sampling without replacement (seeded, original order kept)",
      {at_least(integer_param("count", 1000, "points", "Points to keep"), 0),
       at_least(integer_param("seed", 0, "", "Random seed"), 0)},
      [](const PointCloud& c, const ParamValues& p, StageContext&) {
        return random_sample(
            c, {.count = count(p, "count"), .seed = static_cast<std::uint64_t>(p.integer("seed"))});
      }));
  r.add(cloud_filter(
      "filters.farthest", "Farthest point sampling: each point the farthest from those chosen",
      {at_least(integer_param("count", 1000, "points", "Points to keep"), 0),
       at_least(integer_param("start_index", -1, "",
                              "Index of the first point chosen (-1: the first finite point)"),
                -1)},
      [](const PointCloud& c, const ParamValues& p, StageContext& ctx) {
        FarthestPointOptions o{.count = count(p, "count")};
        if (p.integer("start_index") >= 0) o.start_index = count(p, "start_index");
        return farthest_point_sample(c, o, ctx.progress);
      }));
  r.add(cloud_filter("filters.every_nth", "Keep every n-th point",
                     {at_least(integer_param("n", 10, "", "Keep one point in n"), 1),
                      at_least(integer_param("offset", 0, "", "First index kept"), 0)},
                     [](const PointCloud& c, const ParamValues& p, StageContext&) {
                       return every_nth(c, {.n = count(p, "n"), .offset = count(p, "offset")});
                     }));
  r.add(cloud_filter(
      "filters.adaptive_octree",
      "Adaptive octree sampling: split cells while their PCA complexity exceeds tau; one centroid "
      "per leaf",
      {choice_param("criterion", "complexity", {"complexity", "surface_variation"},
                    "complexity: l3/(l2-l1); surface_variation: l1/(l1+l2+l3)"),
       number_param("tau", 1.1, "", "A cell scoring above tau is split"),
       positive(number_param("min_cell_size", 0.01, "m", "Cells this small are never split")),
       at_least(
           number_param("max_cell_size", 0, "m", "Larger cells are always split (0: no limit)"), 0),
       at_least(
           integer_param("min_points", 20, "points", "Cells with fewer points are never split"),
           1)},
      [](const PointCloud& c, const ParamValues& p, StageContext&) {
        return adaptive_octree_sample(
            c, {.criterion = p.text("criterion") == "surface_variation"
                                 ? AdaptiveCriterion::SurfaceVariation
                                 : AdaptiveCriterion::Complexity,
                .tau = p.number("tau"),
                .min_cell_size = static_cast<float>(p.number("min_cell_size")),
                .max_cell_size = static_cast<float>(p.number("max_cell_size")),
                .min_points = count(p, "min_points")});
      }));
}

void add_selection(StageRegistry& r) {
  r.add(cloud_filter(
      "filters.pass_through", "Keep points whose field value lies in [min, max]",
      {string_param("field", "z",
                    "x y z normal_x normal_y normal_z intensity r g b, or an extra field"),
       at_least(integer_param("component", 0, "", "Value index within a multi-valued field"), 0),
       number_param("min", -1e30, "", "Lowest value kept (field units)"),
       number_param("max", 1e30, "", "Highest value kept (field units)"),
       bool_param("negative", false, "Keep the points outside [min, max] instead"),
       keep_organized()},
      [](const PointCloud& c, const ParamValues& p, StageContext&) {
        return pass_through(c, {.field = p.text("field"),
                                .component = count(p, "component"),
                                .min = p.number("min"),
                                .max = p.number("max"),
                                .negative = p.flag("negative"),
                                .keep_organized = p.flag("keep_organized")});
      }));
  r.add(cloud_filter(
      "filters.crop", "Keep points inside an (optionally oriented) box",
      {vector3_param("min", {-1, -1, -1}, "m", "Box corner in the box frame"),
       vector3_param("max", {1, 1, 1}, "m", "Box corner in the box frame"),
       matrix4_param("pose", "Box frame to cloud frame, row-major 4x4 rigid transform"),
       bool_param("negative", false, "Keep the points outside the box instead"), keep_organized()},
      [](const PointCloud& c, const ParamValues& p, StageContext&) {
        return crop_box(c, {.min = vec3(p, "min"),
                            .max = vec3(p, "max"),
                            .pose = pose(p, "pose"),
                            .negative = p.flag("negative"),
                            .keep_organized = p.flag("keep_organized")});
      }));
  r.add(cloud_filter(
      "filters.crop_prism",
      "Keep points inside a prism: a polygon extruded along its normal between two heights",
      {points3_param("polygon", "m",
                     "Polygon vertices in order, roughly coplanar; its normal by the right-hand "
                     "rule (counter-clockwise seen from where it points)"),
       number_param("height_min", 0, "m", "Lowest signed height above the polygon's plane kept"),
       number_param("height_max", 1, "m", "Highest signed height above the polygon's plane kept"),
       bool_param("negative", false, "Keep the points outside the prism instead"),
       keep_organized()},
      [](const PointCloud& c, const ParamValues& p, StageContext&) {
        return crop_prism(c, {.polygon = points3(p, "polygon"),
                              .height_min = static_cast<float>(p.number("height_min")),
                              .height_max = static_cast<float>(p.number("height_max")),
                              .negative = p.flag("negative"),
                              .keep_organized = p.flag("keep_organized")});
      }));
  r.add(cloud_filter(
      "filters.statistical_outlier",
      "Remove points whose mean distance to their k neighbours is unusually large (as PCL)",
      {at_least(integer_param("k", 50, "points", "Neighbours averaged"), 1),
       number_param("std_ratio", 1.0, "", "Outlier above mean + std_ratio * stddev"),
       bool_param("return_removed", false, "Output the outliers instead"), keep_organized()},
      [](const PointCloud& c, const ParamValues& p, StageContext& ctx) {
        return statistical_outlier_removal(c,
                                           {.k = count(p, "k"),
                                            .std_ratio = p.number("std_ratio"),
                                            .return_removed = p.flag("return_removed"),
                                            .keep_organized = p.flag("keep_organized")},
                                           ctx.progress);
      }));
  r.add(cloud_filter(
      "filters.radius_outlier", "Remove points with fewer than min_neighbors others within radius",
      {positive(number_param("radius", 0.05, "m", "Neighbourhood radius")),
       at_least(integer_param("min_neighbors", 2, "points", "Other points needed within radius"),
                0),
       bool_param("return_removed", false, "Output the outliers instead"), keep_organized()},
      [](const PointCloud& c, const ParamValues& p, StageContext& ctx) {
        return radius_outlier_removal(c,
                                      {.radius = p.number("radius"),
                                       .min_neighbors = count(p, "min_neighbors"),
                                       .return_removed = p.flag("return_removed"),
                                       .keep_organized = p.flag("keep_organized")},
                                      ctx.progress);
      }));
}

void add_depth(StageRegistry& r) {
  r.add(cloud_filter(
      "filters.median_depth", "Median filter on the depth of an organized cloud (stays organized)",
      {at_least(integer_param("window", 5, "px", "Odd window size"), 1),
       at_least(number_param("max_depth_change", 0, "m",
                             "Only depths this close to the centre's count (0: all)"),
                0)},
      [](const PointCloud& c, const ParamValues& p, StageContext&) {
        return median_filter_depth(
            c, {.window = count(p, "window"), .max_depth_change = p.number("max_depth_change")});
      }));
  r.add(cloud_filter(
      "filters.bilateral_depth",
      "Bilateral filter on the depth of an organized cloud (stays organized)",
      {positive(number_param("sigma_spatial", 2.0, "px", "Gaussian width over pixels")),
       positive(number_param("sigma_depth", 0.02, "m", "Gaussian width over depth differences")),
       at_least(integer_param("window", 0, "px", "Odd window size (0: from sigma_spatial)"), 0)},
      [](const PointCloud& c, const ParamValues& p, StageContext&) {
        return bilateral_filter_depth(c, {.sigma_spatial = p.number("sigma_spatial"),
                                          .sigma_depth = p.number("sigma_depth"),
                                          .window = count(p, "window")});
      }));
  r.add(cloud_filter(
      "filters.fill_holes",
      "Fill missing depth of an organized cloud inward from valid neighbours (intrinsics "
      "estimated)",
      {at_least(integer_param("max_iterations", 0, "", "Growth steps (0: no limit)"), 0),
       at_least(integer_param("max_hole_size", 1000, "px", "Larger holes stay empty (0: no limit)"),
                0),
       at_least(number_param("fx", 0, "px", "Focal length x (0: estimate all four from the cloud)"),
                0),
       at_least(number_param("fy", 0, "px", "Focal length y"), 0),
       number_param("cx", 0, "px", "Principal point x"),
       number_param("cy", 0, "px", "Principal point y"),
       bool_param("extrapolate", false,
                  "Extrapolate inverse depth from the pixel beyond each neighbour (exact on "
                  "planes, noisier)")},
      [](const PointCloud& c, const ParamValues& p, StageContext&) {
        FillDepthHolesOptions o{.max_iterations = count(p, "max_iterations"),
                                .max_hole_size = count(p, "max_hole_size"),
                                .extrapolate = p.flag("extrapolate")};
        if (p.number("fx") > 0 && p.number("fy") > 0) {
          o.intrinsics = PinholeIntrinsics{c.width,        c.height,       p.number("fx"),
                                           p.number("fy"), p.number("cx"), p.number("cy")};
        }
        return fill_depth_holes(c, o).cloud;
      }));
}

}  // namespace

void register_filter_stages(StageRegistry& r) {
  add_downsampling(r);
  add_selection(r);
  add_depth(r);
}

}  // namespace cloudforge::pipeline
