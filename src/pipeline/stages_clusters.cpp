// Clustering and region-growing stages: labels as the per-point fields `cluster_id` (clusters)
// and `segment_id` (regions), largest or first grown first.
#include <limits>
#include <string>
#include <vector>

#include "cloudforge/pipeline/registry.hpp"
#include "cloudforge/segmentation/cluster_labels.hpp"
#include "cloudforge/segmentation/dbscan.hpp"
#include "cloudforge/segmentation/euclidean_clusters.hpp"
#include "cloudforge/segmentation/region_growing.hpp"
#include "cloudforge/segmentation/supervoxels.hpp"
#include "pipeline/stage_helpers.hpp"

namespace cloudforge::pipeline {
namespace {

// 0 stands for "no limit" where the library's default is infinite (JSON has no infinity).
std::size_t or_no_limit(std::size_t v) {
  return v == 0 ? std::numeric_limits<std::size_t>::max() : v;
}

// Clusters outside [min_cluster_size, max_cluster_size] are dropped; max 0 = no limit.
std::vector<ParamProblem> size_range(std::size_t min, std::size_t max) {
  if (max == 0 || min <= max) return {};
  return {{"min_cluster_size", "must be <= max_cluster_size (0: no limit)", {"max_cluster_size"}}};
}

void report(StageContext& ctx, const Clusters& c, const std::string& what) {
  if (c.size() == 0) detail::warn(ctx, "no " + what + " found");
  ctx.progress.update(1, std::to_string(c.size()) + " " + what + ", " + std::to_string(c.dropped) +
                             " dropped by size");
}

struct EuclideanStageOptions : EuclideanClusterOptions {
  std::size_t size_limit = 0;  // points; 0 = no limit
};

StageDefinition euclidean_stage() {
  StageParams<EuclideanStageOptions> p;
  p.add("tolerance", &EuclideanStageOptions::tolerance, "m",
        "Points at most this far apart join one cluster")
      .above(0);
  p.add("min_cluster_size", &EuclideanStageOptions::min_cluster_size, "points",
        "Smaller clusters are dropped (cluster_id -1)")
      .at_least(1);
  p.add("max_cluster_size", &EuclideanStageOptions::size_limit, "points",
        "Larger clusters are dropped, not split (0 = no limit)");
  return detail::cloud_feature(
      "segmentation.euclidean_clusters",
      "Euclidean cluster extraction (PCL's): connected parts of the radius graph, as the field "
      "cluster_id, largest first",
      std::move(p), {"cluster_id"},
      [](PointCloud& c, const EuclideanStageOptions& o, StageContext& ctx) {
        EuclideanClusterOptions e = o;
        e.max_cluster_size = or_no_limit(o.size_limit);
        report(ctx, add_euclidean_clusters(c, e, ctx.progress), "clusters");
      },
      [](const EuclideanStageOptions& o) { return size_range(o.min_cluster_size, o.size_limit); });
}

StageDefinition dbscan_stage() {
  StageParams<DbscanOptions> p;
  p.add("eps", &DbscanOptions::eps, "m", "Neighbourhood radius").above(0);
  p.add("min_points", &DbscanOptions::min_points, "points",
        "Neighbours within eps (itself included) that make a core point")
      .at_least(1);
  return detail::cloud_feature(
      "segmentation.dbscan",
      "DBSCAN density clustering (Open3D's labels), as the field cluster_id (-1 = noise); bounded "
      "memory",
      std::move(p), {"cluster_id"}, [](PointCloud& c, const DbscanOptions& o, StageContext& ctx) {
        report(ctx, add_dbscan(c, o, ctx.progress), "clusters");
      });
}

struct RegionStageOptions : RegionGrowingOptions {
  std::size_t size_limit = 0;  // points; 0 = no limit
};

StageDefinition region_growing_stage() {
  StageParams<RegionStageOptions> p;
  p.add("k", &RegionStageOptions::k, "", "Nearest neighbours examined per point").at_least(2);
  p.add("smoothness_deg", &RegionStageOptions::smoothness_deg, "deg",
        "A neighbour joins when its normal is within this angle")
      .above(0)
      .at_most(90);
  p.add("curvature_threshold", &RegionStageOptions::curvature_threshold, "",
        "A point more curved joins but grows no further")
      .at_least(0);
  p.add("min_cluster_size", &RegionStageOptions::min_cluster_size, "points",
        "Smaller regions are dropped (segment_id -1)")
      .at_least(1);
  p.add("max_cluster_size", &RegionStageOptions::size_limit, "points",
        "Larger regions are dropped (0 = no limit)");
  return detail::cloud_feature(
      "segmentation.region_growing",
      "Region growing by normal angle and curvature (PCL's RegionGrowing), as the field "
      "segment_id (needs normals and curvature: features.normals)",
      std::move(p), {"segment_id"},
      [](PointCloud& c, const RegionStageOptions& o, StageContext& ctx) {
        RegionGrowingOptions r = o;
        r.max_cluster_size = or_no_limit(o.size_limit);
        const Clusters regions = estimate_region_growing(c, r, ctx.progress);
        add_cluster_labels(c, regions.labels, "segment_id");
        report(ctx, regions, "regions");
      },
      [](const RegionStageOptions& o) { return size_range(o.min_cluster_size, o.size_limit); });
}

struct ColorRegionStageOptions : ColorRegionGrowingOptions {
  std::size_t size_limit = 0;  // points; 0 = no limit
};

StageDefinition color_region_growing_stage() {
  StageParams<ColorRegionStageOptions> p;
  p.add("point_color_threshold", &ColorRegionStageOptions::point_color_threshold, "rgb",
        "A neighbour joins when its colour is at most this far (0..255 channels)")
      .at_least(0);
  p.add("region_color_threshold", &ColorRegionStageOptions::region_color_threshold, "rgb",
        "Neighbouring regions merge when their mean colours are nearer")
      .at_least(0);
  p.add("distance_threshold", &ColorRegionStageOptions::distance_threshold, "m",
        "Regions with points this close are neighbours")
      .above(0);
  p.add("k", &ColorRegionStageOptions::k, "", "Nearest neighbours examined per point while growing")
      .at_least(2);
  p.add("region_neighbors", &ColorRegionStageOptions::region_neighbors, "",
        "Nearest points scanned for neighbouring regions (>= k)")
      .at_least(2);
  p.add("min_cluster_size", &ColorRegionStageOptions::min_cluster_size, "points",
        "Smaller regions merge into their nearest neighbour, else are dropped (segment_id -1)")
      .at_least(1);
  p.add("max_cluster_size", &ColorRegionStageOptions::size_limit, "points",
        "Larger regions are dropped (0 = no limit)");
  return detail::cloud_feature(
      "segmentation.color_region_growing",
      "Region growing by colour (PCL's RegionGrowingRGB): regions of similar colour, then similar "
      "neighbouring regions merged, as the field segment_id (needs colours)",
      std::move(p), {"segment_id"},
      [](PointCloud& c, const ColorRegionStageOptions& o, StageContext& ctx) {
        ColorRegionGrowingOptions r = o;
        r.max_cluster_size = or_no_limit(o.size_limit);
        const Clusters regions = estimate_color_region_growing(c, r, ctx.progress);
        add_cluster_labels(c, regions.labels, "segment_id");
        report(ctx, regions, "regions");
      },
      [](const ColorRegionStageOptions& o) {
        std::vector<ParamProblem> out = size_range(o.min_cluster_size, o.size_limit);
        if (o.region_neighbors < o.k) {
          out.push_back({"region_neighbors", "must be >= k", {"k"}});
        }
        return out;
      });
}

StageDefinition supervoxels_stage() {
  StageParams<SupervoxelOptions> p;
  p.add("voxel_resolution", &SupervoxelOptions::voxel_resolution, "m",
        "Edge of the voxels that are grown")
      .above(0);
  p.add("seed_resolution", &SupervoxelOptions::seed_resolution, "m",
        "Seed grid spacing, about the supervoxels' size (>= voxel_resolution)")
      .above(0);
  p.add("color_importance", &SupervoxelOptions::color_importance, "",
        "Weight of the colour distance")
      .at_least(0);
  p.add("spatial_importance", &SupervoxelOptions::spatial_importance, "",
        "Weight of the distance to the supervoxel's centre")
      .at_least(0);
  p.add("normal_importance", &SupervoxelOptions::normal_importance, "",
        "Weight of the normals' angle")
      .at_least(0);
  p.add("refinement_iterations", &SupervoxelOptions::refinement_iterations, "",
        "Rounds regrown from each supervoxel's centroid (PCL's refineSupervoxels)")
      .at_most(100);
  p.add("label_every_voxel", &SupervoxelOptions::label_every_voxel, "",
        "Voxels no seed reached join a neighbour or form their own supervoxel (false: -1, as "
        "PCL)");
  return detail::cloud_feature(
      "segmentation.supervoxels",
      "Supervoxels (VCCS, PCL's SupervoxelClustering): compact patches of similar colour and "
      "orientation grown from a seed grid, as the field supervoxel_id",
      std::move(p), {"supervoxel_id"},
      [](PointCloud& c, const SupervoxelOptions& o, StageContext& ctx) {
        const Supervoxels s = add_supervoxels(c, o, ctx.progress);
        report(ctx, s.clusters, "supervoxels");
      },
      [](const SupervoxelOptions& o) {
        std::vector<ParamProblem> out;
        if (o.seed_resolution < o.voxel_resolution) {
          out.push_back({"seed_resolution", "must be >= voxel_resolution", {"voxel_resolution"}});
        }
        if (o.color_importance == 0 && o.spatial_importance == 0 && o.normal_importance == 0) {
          out.push_back({"spatial_importance",
                         "one of the three importances must be > 0",
                         {"color_importance", "normal_importance"}});
        }
        return out;
      });
}

}  // namespace

void register_cluster_stages(StageRegistry& r) {
  r.add(euclidean_stage());
  r.add(dbscan_stage());
  r.add(region_growing_stage());
  r.add(color_region_growing_stage());
  r.add(supervoxels_stage());
}

}  // namespace cloudforge::pipeline
