// Hull and Delaunay stages (Qhull): a cloud in, a mesh out.
#include <cstdio>
#include <string>

#include "cloudforge/core/named_values.hpp"
#include "cloudforge/pipeline/registry.hpp"
#include "cloudforge/surface/delaunay_2d5.hpp"
#include "cloudforge/surface/hulls.hpp"
#include "pipeline/stage_helpers.hpp"

namespace cloudforge::pipeline {
namespace {

struct HullStageOptions {
  std::size_t dimension = 3;  // 3: in space; 2: on the points' least-squares plane
  double alpha = 0;           // metres (alpha hull only)
  bool include_sheets = false;
};

std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

std::string hull_summary(const HullResult& r) {
  std::string s =
      std::to_string(r.mesh.triangles.size()) + " triangles, area " + short_number(r.area) + " m^2";
  if (r.polygons.empty()) return s + ", volume " + short_number(r.volume) + " m^3";
  return s + ", " + std::to_string(r.polygons.size()) + " boundary loops";
}

StageDefinition convex_hull_stage() {
  StageParams<HullStageOptions> p;
  p.add("dimension", &HullStageOptions::dimension, "",
        "3: the hull in space; 2: the hull of the points projected on their least-squares plane")
      .at_least(2)
      .at_most(3);
  return detail::cloud_to_mesh(
      "surface.convex_hull",
      "Convex hull (Qhull): a closed mesh over the hull's points, or the region of planar points "
      "(dimension 2)",
      std::move(p), [](const PointCloud& c, const HullStageOptions& o, StageContext& ctx) {
        HullResult r = convex_hull(c, {.dimension = static_cast<int>(o.dimension)});
        ctx.progress.update(1, hull_summary(r));
        return std::move(r.mesh);
      });
}

StageDefinition alpha_hull_stage() {
  StageParams<HullStageOptions> p;
  p.add("alpha", &HullStageOptions::alpha, "m",
        "Delaunay simplices with a larger circumradius are dropped (PCL ConcaveHull's alpha)")
      .above(0)
      .no_default();
  p.add("dimension", &HullStageOptions::dimension, "",
        "3: tetrahedra in space; 2: triangles of the points projected on their plane")
      .at_least(2)
      .at_most(3);
  p.add("include_sheets", &HullStageOptions::include_sheets, "",
        "3D: also the small triangles that bound no kept tetrahedron (PCL's output on one-layer "
        "scans; the mesh is then open)");
  return detail::cloud_to_mesh(
      "surface.alpha_hull",
      "Alpha (concave) hull (Qhull Delaunay): the boundary of the simplices no larger than alpha",
      std::move(p), [](const PointCloud& c, const HullStageOptions& o, StageContext& ctx) {
        HullResult r = alpha_hull(c, {.alpha = o.alpha,
                                      .dimension = static_cast<int>(o.dimension),
                                      .include_sheets = o.include_sheets});
        if (r.mesh.triangles.empty()) {
          detail::warn(ctx, "no simplex is as small as alpha: raise it");
        }
        ctx.progress.update(1, hull_summary(r) + ", " + std::to_string(r.kept_simplices) + " of " +
                                   std::to_string(r.delaunay_simplices) + " simplices kept");
        return std::move(r.mesh);
      });
}

enum class UpAxis { Z, Y, X, Fitted };
inline constexpr NamedValue<UpAxis> kUpAxisNames[] = {
    {UpAxis::Z, "z"}, {UpAxis::Y, "y"}, {UpAxis::X, "x"}, {UpAxis::Fitted, "fitted"}};

struct Delaunay2d5StageOptions {
  UpAxis up = UpAxis::Z;
  double max_edge_length = 0;
};

StageDefinition delaunay_2d5_stage() {
  StageParams<Delaunay2d5StageOptions> p;
  p.add("up", &Delaunay2d5StageOptions::up, kUpAxisNames,
        "The height axis; fitted: the normal of the points' least-squares plane");
  p.add("max_edge_length", &Delaunay2d5StageOptions::max_edge_length, "m",
        "Triangles with a longer edge (in the projection plane) are dropped: holes and concave "
        "borders stay open (0 = keep all)")
      .at_least(0);
  return detail::cloud_to_mesh(
      "surface.delaunay_2d5",
      "2.5D Delaunay triangulation (Qhull) of terrain-like points by their projection along the "
      "up axis; vertices are the input points",
      std::move(p), [](const PointCloud& c, const Delaunay2d5StageOptions& o, StageContext& ctx) {
        const Eigen::Vector3d axes[] = {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY(),
                                        Eigen::Vector3d::UnitX(), Eigen::Vector3d::Zero()};
        Delaunay2d5Result r = delaunay_2d5(
            c, {.up = axes[static_cast<int>(o.up)], .max_edge_length = o.max_edge_length});
        ctx.progress.update(1, std::to_string(r.mesh.triangles.size()) + " triangles, " +
                                   std::to_string(r.long_triangles) + " too long, " +
                                   std::to_string(r.degenerate_triangles) + " degenerate, " +
                                   std::to_string(r.unused) + " points unused");
        return std::move(r.mesh);
      });
}

}  // namespace

void register_hull_stages(StageRegistry& r) {
  r.add(convex_hull_stage());
  r.add(alpha_hull_stage());
  r.add(delaunay_2d5_stage());
}

}  // namespace cloudforge::pipeline
