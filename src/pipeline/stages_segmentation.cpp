// Model-fitting segmentation stages: sample consensus and the planes of organized clouds, as the
// field `segment_id` or the models' points kept or removed.
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "cloudforge/core/named_values.hpp"
#include "cloudforge/pipeline/registry.hpp"
#include "cloudforge/segmentation/cluster_labels.hpp"
#include "cloudforge/segmentation/organized_planes.hpp"
#include "cloudforge/segmentation/sample_consensus.hpp"
#include "pipeline/stage_helpers.hpp"

namespace cloudforge::pipeline {
namespace {

// What a model-fitting stage gives: the cloud labelled, or only the models' points, or the rest.
enum class SacOutput { Label, Inliers, Outliers };
inline constexpr NamedValue<SacOutput> kSacOutputNames[] = {{SacOutput::Label, "label"},
                                                            {SacOutput::Inliers, "inliers"},
                                                            {SacOutput::Outliers, "outliers"}};

struct SacStageOptions : SacOptions {
  SacOutput output = SacOutput::Label;
  std::size_t max_models = 1;  // models extracted one after another
  std::size_t min_inliers = 100;
  double radius_limit = 0;  // metres; 0 = no upper limit
};

// The cloud with `labels` as segment_id, or only its labelled (inliers) or unlabelled finite
// (outliers) points.
PointCloud labelled_output(const PointCloud& c, const std::vector<std::int32_t>& labels,
                           SacOutput output) {
  if (output == SacOutput::Label) {
    PointCloud out = c;
    add_cluster_labels(out, labels, "segment_id");
    return out;
  }
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < c.size(); ++i) {
    // NaN points are never inliers, and are no "rest" worth keeping either.
    if ((labels[i] >= 0) == (output == SacOutput::Inliers) && is_finite(c.points[i])) {
      keep.push_back(i);
    }
  }
  return c.select(keep);
}

std::string coefficients_text(const SacResult& r) {
  std::string s;
  for (double c : r.coefficients) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%s%.6g", s.empty() ? "" : " ", c);
    s += buf;
  }
  return s;
}

StageDefinition sac_stage() {
  StageParams<SacStageOptions> p;
  p.add("model", &SacStageOptions::model, kSacModelNames, "The shape fitted");
  p.add("method", &SacStageOptions::method, kSacMethodNames,
        "ransac, msac (truncated distances), mlesac (likelihood), lo_ransac (local optimisation)");
  p.add("distance_threshold", &SacStageOptions::distance_threshold, "m",
        "Points this close to the model are its inliers")
      .above(0);
  p.add("max_iterations", &SacStageOptions::max_iterations, "", "Hypotheses scored at most")
      .at_least(1);
  p.add("confidence", &SacStageOptions::confidence, "",
        "Stop once an all-inlier sample was drawn this likely")
      .above(0)
      .below(1);
  p.add("seed", &SacStageOptions::seed, "", "The same seed, the same model on any thread count");
  p.add("axis", &SacStageOptions::axis, "", "perpendicular_plane, parallel_plane: the axis");
  p.add("max_axis_angle_deg", &SacStageOptions::max_axis_angle_deg, "deg",
        "perpendicular_plane, parallel_plane: tolerance to the axis")
      .above(0)
      .at_most(90);
  p.add("use_normals", &SacStageOptions::use_normals, "",
        "Blend the normals' angle into the distance (PCL's SACMODEL_NORMAL_*)");
  p.add("normal_distance_weight", &SacStageOptions::normal_distance_weight, "",
        "Weight of the normals' angle in the blended distance")
      .at_least(0)
      .at_most(1);
  p.add("min_radius", &SacStageOptions::min_radius, "m",
        "circle, sphere, cylinder: smaller ones are rejected")
      .at_least(0);
  p.add("max_radius", &SacStageOptions::radius_limit, "m",
        "circle, sphere, cylinder: larger ones are rejected (0 = no limit)")
      .at_least(0);
  p.add("lo_iterations", &SacStageOptions::lo_iterations, "",
        "lo_ransac: inner draws per local optimisation")
      .at_least(1)
      .at_most(10000);
  p.add("refine", &SacStageOptions::refine, "", "Least-squares refit on the inliers");
  p.add("max_models", &SacStageOptions::max_models, "",
        "Models extracted one after another (segment_id 0, 1, ...)")
      .at_least(1)
      .at_most(1000);
  p.add("min_inliers", &SacStageOptions::min_inliers, "points",
        "With max_models > 1: stop when a model would have fewer inliers")
      .at_least(1);
  p.add("output", &SacStageOptions::output, kSacOutputNames,
        "label: every point, with segment_id (-1 = no model); inliers: the models' points; "
        "outliers: the rest (e.g. the scene without its table)");
  return detail::cloud_filter(
      "segmentation.sac",
      "Sample consensus model fitting (RANSAC family): planes, lines, circles, spheres, "
      "cylinders, cones; one model or several in turn",
      std::move(p),
      [](const PointCloud& c, const SacStageOptions& o, StageContext& ctx) {
        SacOptions sac = o;
        if (o.radius_limit > 0) sac.max_radius = o.radius_limit;
        std::vector<SacResult> models;
        if (o.max_models == 1) {
          models.push_back(estimate_sample_consensus(c, sac, ctx.progress));
        } else {
          MultiModelResult m = extract_models(
              c, {.sac = sac, .min_inliers = o.min_inliers, .max_models = o.max_models},
              ctx.progress);
          models = std::move(m.models);
        }
        std::vector<std::int32_t> labels(c.size(), -1);
        std::size_t labelled = 0;
        for (std::size_t m = 0; m < models.size(); ++m) {
          for (std::size_t i : models[m].inliers) labels[i] = static_cast<std::int32_t>(m);
          labelled += models[m].inliers.size();
          if (!models[m].note.empty()) detail::warn(ctx, models[m].note);
          if (models[m].inlier_count > 0 && !models[m].converged) {
            detail::warn(ctx, "model " + std::to_string(m) +
                                  ": max_iterations ran out before the confidence was reached");
          }
        }
        if (labelled == 0) detail::warn(ctx, "no model found: every point is left unlabelled");
        ctx.progress.update(
            1, std::to_string(models.size()) + " models, " + std::to_string(labelled) + " inliers" +
                   (models.empty() ? "" : ", first " + coefficients_text(models[0])));
        return labelled_output(c, labels, o.output);
      },
      [](const SacStageOptions& o) {
        std::vector<ParamProblem> out;
        if (o.radius_limit > 0 && !(o.radius_limit > o.min_radius)) {
          out.push_back({"max_radius", "must be > min_radius (or 0: no limit)", {"min_radius"}});
        }
        return out;
      });
}

struct OrganizedPlanesStageOptions : OrganizedPlaneOptions {
  SacOutput output = SacOutput::Label;
};

StageDefinition organized_planes_stage() {
  StageParams<OrganizedPlanesStageOptions> p;
  p.add("min_inliers", &OrganizedPlanesStageOptions::min_inliers, "pixels",
        "Smaller planar regions are not planes")
      .at_least(1);
  p.add("angular_threshold_deg", &OrganizedPlanesStageOptions::angular_threshold_deg, "deg",
        "Neighbours whose normals differ more are not joined")
      .above(0)
      .at_most(90);
  p.add("distance_threshold", &OrganizedPlanesStageOptions::distance_threshold, "m",
        "Neighbours whose plane offsets differ more are not joined (times depth squared with "
        "depth_scaled_distance)")
      .above(0);
  p.add("depth_scaled_distance", &OrganizedPlanesStageOptions::depth_scaled_distance, "",
        "Scale distance_threshold by the depth squared, as PCL (depth noise grows so)");
  p.add("max_curvature", &OrganizedPlanesStageOptions::max_curvature, "",
        "Regions more curved (surface variation) are not planes")
      .above(0)
      .at_most(1.0 / 3);
  p.add("output", &OrganizedPlanesStageOptions::output, kSacOutputNames,
        "label: every pixel, with segment_id (the plane, largest first; -1 = none), the layout "
        "kept; inliers: the planes' points; outliers: the rest");
  return detail::cloud_filter(
      "segmentation.organized_planes",
      "Planar regions of an organized cloud (PCL's OrganizedMultiPlaneSegmentation): connected "
      "pixels whose normals and offsets agree, each with its least-squares plane",
      std::move(p),
      [](const PointCloud& c, const OrganizedPlanesStageOptions& o, StageContext& ctx) {
        const OrganizedPlanesResult r = segment_organized_planes(c, o, ctx.progress);
        if (r.planes.empty()) detail::warn(ctx, "no planar region found: every pixel unlabelled");
        std::string first;
        if (!r.planes.empty()) {
          char buf[96];
          const auto& k = r.planes[0].coefficients;
          std::snprintf(buf, sizeof(buf), ", largest %zu pixels, %.4g %.4g %.4g %.4g",
                        r.planes[0].inliers.size(), k[0], k[1], k[2], k[3]);
          first = buf;
        }
        ctx.progress.update(1, std::to_string(r.planes.size()) + " planes" + first);
        return labelled_output(c, r.labels, o.output);
      });
}

}  // namespace

void register_segmentation_stages(StageRegistry& r) {
  r.add(sac_stage());
  r.add(organized_planes_stage());
}

}  // namespace cloudforge::pipeline
