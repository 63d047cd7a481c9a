// Segmentation stages over two clouds: the points of a scene inside a prism over another cloud's
// plane (the objects on a table), and the points of one cloud another does not explain.
#include <algorithm>
#include <string>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/named_values.hpp"
#include "cloudforge/pipeline/registry.hpp"
#include "cloudforge/segmentation/polygonal_prism.hpp"
#include "cloudforge/segmentation/segment_differences.hpp"
#include "pipeline/stage_helpers.hpp"

namespace cloudforge::pipeline {
namespace {

// Which side of a selection a stage outputs.
enum class Side { Selected, Rest };

std::vector<std::size_t> finite_indices(const PointCloud& c) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (is_finite(c.points[i])) out.push_back(i);
  }
  return out;
}

// The finite points of `c` on the chosen side of `selected` (ascending indices).
PointCloud pick(const PointCloud& c, const std::vector<std::size_t>& selected, Side side) {
  if (side == Side::Selected) return c.select(selected);
  std::vector<char> in(c.size(), 0);
  for (std::size_t i : selected) in[i] = 1;
  std::vector<std::size_t> rest;
  for (std::size_t i : finite_indices(c)) {
    if (!in[i]) rest.push_back(i);
  }
  return c.select(rest);
}

constexpr NamedValue<Side> kPrismSideNames[] = {{Side::Selected, "inside"},
                                                {Side::Rest, "outside"}};

struct PrismStageOptions {
  double height_min = PolygonalPrismOptions{}.height_min;
  double height_max = PolygonalPrismOptions{}.height_max;
  bool convex_hull = true;
  Side output = Side::Selected;
};

StageDefinition prism_stage() {
  StageParams<PrismStageOptions> p;
  p.add("height_min", &PrismStageOptions::height_min, "m",
        "Lowest height above the base's plane kept (towards the sensor; e.g. 0.01 leaves the "
        "table out)");
  p.add("height_max", &PrismStageOptions::height_max, "m", "Highest height kept");
  p.add("convex_hull", &PrismStageOptions::convex_hull, "",
        "The base polygon is the convex hull of the base cloud (false: the base cloud's points "
        "are the polygon's vertices, in order)");
  p.add("output", &PrismStageOptions::output, kPrismSideNames,
        "inside: the points in the prism; outside: the other finite points");
  StageDefinition s = detail::bound_stage(
      "segmentation.polygonal_prism",
      "Points of the scene in a prism over a planar base (PCL's ExtractPolygonalPrismData): the "
      "objects on a table, given the table's points as the base",
      std::move(p),
      [](const std::vector<Data>& in, const PrismStageOptions& o, StageContext& ctx) {
        const PointCloud& scene = *in.at(0).cloud;
        const PointCloud& base = *in.at(1).cloud;
        PolygonalPrismOptions prism{
            .convex_hull = o.convex_hull, .height_min = o.height_min, .height_max = o.height_max};
        for (std::size_t i : finite_indices(base)) prism.polygon.push_back(base.points[i]);
        // No table found upstream (too few points, or all on one line): an empty selection,
        // said, not a failed pipeline.
        const auto no_prism = [&](const std::string& why) {
          detail::warn(ctx, "the base " + why + ": no prism, nothing inside");
          return Data::of(pick(scene, {}, o.output));
        };
        if (prism.polygon.size() < 3) return no_prism("has fewer than 3 finite points");
        PolygonalPrismResult r;
        try {
          r = estimate_polygonal_prism(scene, prism, ctx.progress);
        } catch (const InvalidArgument& e) {
          if (e.option() != "polygon") throw;
          return no_prism(std::string(e.what()).substr(e.option().size() + 2));
        }
        ctx.progress.update(1, std::to_string(r.indices.size()) + " points inside, base of " +
                                   std::to_string(r.base.size()) + " corners");
        return Data::of(pick(scene, r.indices, o.output));
      },
      [](const PrismStageOptions& o) {
        std::vector<ParamProblem> out;
        if (!(o.height_max >= o.height_min)) {
          out.push_back({"height_max", "must be >= height_min", {"height_min"}});
        }
        return out;
      });
  s.inputs = {{"in", kPointCloud, false}, {"base", kPointCloud, false}};
  return s;
}

constexpr NamedValue<Side> kDifferenceSideNames[] = {{Side::Selected, "different"},
                                                     {Side::Rest, "same"}};

struct DifferenceStageOptions : SegmentDifferencesOptions {
  Side output = Side::Selected;
};

StageDefinition segment_differences_stage() {
  StageParams<DifferenceStageOptions> p;
  p.add("distance", &DifferenceStageOptions::distance, "m",
        "Points of the input farther than this from every reference point differ")
      .above(0);
  p.add("output", &DifferenceStageOptions::output, kDifferenceSideNames,
        "different: the input's points the reference does not explain; same: the others");
  StageDefinition s = detail::bound_stage(
      "segmentation.segment_differences",
      "Points of the input farther than a distance from the reference cloud (PCL's "
      "SegmentDifferences): change between two scans",
      std::move(p),
      [](const std::vector<Data>& in, const DifferenceStageOptions& o, StageContext& ctx) {
        const PointCloud& a = *in.at(0).cloud;
        const PointCloud& b = *in.at(1).cloud;
        // A cloud's first finite point tells whether it has any (no index list built for it).
        const auto has_finite = [](const PointCloud& c) {
          return std::any_of(c.points.begin(), c.points.end(),
                             [](const Eigen::Vector3f& q) { return is_finite(q); });
        };
        std::vector<std::size_t> differ;
        if (!has_finite(a)) {
          detail::warn(ctx, "the input has no finite point: nothing differs");
        } else if (!has_finite(b)) {
          detail::warn(ctx, "the reference has no finite point: every input point differs");
          differ = finite_indices(a);
        } else {
          differ = estimate_segment_differences(a, b, o, ctx.progress).indices;
        }
        ctx.progress.update(1, std::to_string(differ.size()) + " points differ");
        return Data::of(pick(a, differ, o.output));
      });
  s.inputs = {{"in", kPointCloud, false}, {"reference", kPointCloud, false}};
  return s;
}

}  // namespace

void register_segmentation_pair_stages(StageRegistry& r) {
  r.add(prism_stage());
  r.add(segment_differences_stage());
}

}  // namespace cloudforge::pipeline
