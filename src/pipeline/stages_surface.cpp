// Surface reconstruction stages: a cloud in, a mesh out.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "cloudforge/pipeline/registry.hpp"
#include "cloudforge/surface/ball_pivoting.hpp"
#include "cloudforge/surface/greedy_projection.hpp"
#include "cloudforge/surface/organized_mesh.hpp"
#include "cloudforge/surface/poisson.hpp"
#include "pipeline/stage_helpers.hpp"

namespace cloudforge::pipeline {
namespace {

struct BallPivotingStageOptions {
  double radius = 0;      // metres, the smallest ball; 0 = the cloud's mean spacing
  std::size_t balls = 3;  // radius, 2 radius, 4 radius, ...
  double min_normal_cos = 0;
};

StageDefinition ball_pivoting_stage() {
  StageParams<BallPivotingStageOptions> p;
  p.add("radius", &BallPivotingStageOptions::radius, "m",
        "Radius of the smallest ball (0 = the cloud's mean nearest-neighbour spacing)")
      .at_least(0);
  p.add("balls", &BallPivotingStageOptions::balls, "",
        "Balls rolled, each twice the radius of the one before")
      .at_least(1)
      .at_most(12);
  p.add("min_normal_cos", &BallPivotingStageOptions::min_normal_cos, "",
        "A triangle's normal must agree with its corners' normals by more than this cosine")
      .at_least(-1)
      .below(1);
  return detail::cloud_to_mesh(
      "surface.ball_pivoting",
      "Ball pivoting: balls of growing radius roll over the oriented points and every three "
      "they rest on become a triangle (needs normals)",
      std::move(p), [](const PointCloud& c, const BallPivotingStageOptions& o, StageContext& ctx) {
        BallPivotingOptions options{.auto_balls = o.balls, .min_normal_cos = o.min_normal_cos};
        for (std::size_t i = 0; o.radius > 0 && i < o.balls; ++i) {
          options.radii.push_back(o.radius * static_cast<double>(1u << i));
        }
        BallPivotingResult r = ball_pivoting(c, options, ctx.progress);
        if (r.mesh.triangles.empty()) {
          detail::warn(ctx,
                       "no triangle: no ball rested on three points (check the radius and "
                       "that the normals are unit vectors)");
        }
        ctx.progress.update(1, std::to_string(r.mesh.triangles.size()) + " triangles, " +
                                   std::to_string(r.boundary) + " border edges, " +
                                   std::to_string(r.unused) + " points unused");
        return std::move(r.mesh);
      });
}

// Memory in GiB for the pipeline (the library counts bytes).
struct PoissonStageOptions : PoissonOptions {
  double max_memory_gib = 8;
};

StageDefinition poisson_stage() {
  StageParams<PoissonStageOptions> p;
  p.add("depth", &PoissonStageOptions::depth, "",
        "Finest octree depth: 2^depth cells across the cloud's largest extent")
      .at_least(1)
      .at_most(16);
  p.add("full_depth", &PoissonStageOptions::full_depth, "",
        "Coarsest depth solved, as a complete grid (deeper depths are adaptive)")
      .at_least(1)
      .at_most(16);
  p.add("screening", &PoissonStageOptions::screening, "",
        "Weight pulling the surface through the samples (0 = unscreened Poisson)")
      .at_least(0)
      .at_most(1e6);
  p.add("scale", &PoissonStageOptions::scale, "",
        "The octree's cube over the samples' largest extent")
      .at_least(1)
      .at_most(4);
  p.add("min_samples_to_refine", &PoissonStageOptions::min_samples_to_refine, "points",
        "A depth refines a cell only where its parent holds this many samples (noise stays "
        "smooth)")
      .at_least(0)
      .at_most(64);
  p.add("band", &PoissonStageOptions::band, "cells",
        "Cells kept around the sample cells at each adaptive depth")
      .at_least(1)
      .at_most(4);
  p.add("max_iterations", &PoissonStageOptions::max_iterations, "",
        "Conjugate-gradient iterations per depth")
      .at_least(1);
  p.add("tolerance", &PoissonStageOptions::tolerance, "",
        "Per depth: stop once the residual is this share of the right-hand side")
      .above(0)
      .below(1);
  p.add("trim", &PoissonStageOptions::trim, "",
        "Drop the surface where the sample density is below trim x the median (no skin over "
        "holes; 0 = closed)")
      .at_least(0)
      .below(1);
  p.add("max_memory_gib", &PoissonStageOptions::max_memory_gib, "GiB",
        "Refuse, with the estimate, a reconstruction expected to need more")
      .above(0)
      .at_most(1 << 20);
  return detail::cloud_to_mesh(
      "surface.poisson",
      "Screened Poisson reconstruction (Kazhdan & Hoppe 2013) on an adaptive octree: a closed "
      "surface through oriented points, density per vertex, optional trimming (needs normals)",
      std::move(p),
      [](const PointCloud& c, const PoissonStageOptions& o, StageContext& ctx) {
        PoissonOptions options = o;
        options.max_memory_bytes = static_cast<std::uint64_t>(std::ldexp(o.max_memory_gib, 30));
        PoissonResult r = poisson_reconstruction(c, options, ctx.progress);
        if (r.flipped_normals > kInconsistentNormals) {
          detail::warn(ctx, std::to_string(static_cast<int>(100 * r.flipped_normals)) +
                                "% of neighbouring normals point apart: orient them first "
                                "(features.normals with an orientation), or the surface folds");
        }
        if (r.skipped > 0) {
          detail::warn(
              ctx, std::to_string(r.skipped) + " points skipped (not finite, or no usable normal)");
        }
        if (r.mesh.triangles.empty())
          detail::warn(ctx, "no surface: the function never crossed the iso value");
        ctx.progress.update(1, std::to_string(r.mesh.triangles.size()) + " triangles, " +
                                   std::to_string(r.samples) + " samples, " +
                                   std::to_string(r.trimmed_faces) + " faces trimmed");
        return std::move(r.mesh);
      },
      [](const PoissonStageOptions& o) {
        std::vector<ParamProblem> out;
        if (o.full_depth > o.depth) {
          out.push_back({"full_depth",
                         "full_depth (" + std::to_string(o.full_depth) + ") must be <= depth (" +
                             std::to_string(o.depth) + "): lower full_depth too",
                         {"depth"}});
        }
        return out;
      });
}

StageDefinition organized_mesh_stage() {
  StageParams<OrganizedMeshOptions> p;
  p.add("triangulation", &OrganizedMeshOptions::triangulation, kOrganizedTriangulationNames,
        "adaptive_cut: the diagonal whose corners differ less in depth; left_cut, right_cut: "
        "always that diagonal; quads: two triangles per quad");
  p.add("pixel_step", &OrganizedMeshOptions::pixel_step, "px", "Grid step between vertices")
      .at_least(1);
  p.add("max_edge_length", &OrganizedMeshOptions::max_edge_length, "m",
        "Edge limit a + b d + c d^2: a (all three 0 = no limit)")
      .at_least(0);
  p.add("max_edge_length_per_depth", &OrganizedMeshOptions::max_edge_length_per_depth, "m/m",
        "Edge limit: b, per metre of depth")
      .at_least(0);
  p.add("max_edge_length_per_depth2", &OrganizedMeshOptions::max_edge_length_per_depth2, "m/m^2",
        "Edge limit: c, per square metre of depth")
      .at_least(0);
  p.add("shadow_angle_deg", &OrganizedMeshOptions::shadow_angle_deg, "deg",
        "Faces with an edge within this angle of the viewing ray are dropped (0 = off)")
      .at_least(0)
      .below(90);
  p.add("pixel_indices", &OrganizedMeshOptions::pixel_indices, "",
        "Keep one vertex per pixel (invalid ones NaN) instead of compacting");
  return detail::cloud_to_mesh(
      "surface.organized_fast_mesh",
      "Organized fast mesh (PCL's OrganizedFastMesh): triangles across valid neighbours of an "
      "organized cloud, with edge-length and viewing-angle limits",
      std::move(p), [](const PointCloud& c, const OrganizedMeshOptions& o, StageContext& ctx) {
        OrganizedMeshResult r = organized_fast_mesh(c, o);
        if (r.mesh.triangles.empty()) {
          detail::warn(ctx, "no triangle: no quad of valid pixels passed the limits");
        }
        ctx.progress.update(1, std::to_string(r.mesh.triangles.size()) + " triangles, " +
                                   std::to_string(r.too_long) + " too long, " +
                                   std::to_string(r.at_grazing_angle) + " at a grazing angle");
        return std::move(r.mesh);
      });
}

StageDefinition greedy_projection_stage() {
  StageParams<GreedyProjectionOptions> p;
  p.add("mu", &GreedyProjectionOptions::mu, "",
        "A point's new edges are at most mu times its nearest-neighbour distance")
      .above(0)
      .at_most(1000);
  p.add("search_radius", &GreedyProjectionOptions::search_radius, "m",
        "Longest edge of any triangle (0 = 3 x the cloud's mean nearest-neighbour spacing)")
      .at_least(0);
  p.add("max_neighbors", &GreedyProjectionOptions::maximum_nearest_neighbors, "",
        "Nearest neighbours considered per point")
      .at_least(3)
      .at_most(1000);
  p.add("max_surface_angle_deg", &GreedyProjectionOptions::maximum_surface_angle_deg, "deg",
        "Neighbours whose normals deviate more are never connected")
      .above(0)
      .at_most(180);
  p.add("min_angle_deg", &GreedyProjectionOptions::minimum_angle_deg, "deg",
        "Smallest corner angle of a triangle")
      .at_least(0)
      .below(60);
  p.add("max_angle_deg", &GreedyProjectionOptions::maximum_angle_deg, "deg",
        "Largest corner angle of a triangle")
      .above(60)
      .below(180);
  p.add("normal_consistency", &GreedyProjectionOptions::normal_consistency, "",
        "The normals are consistently oriented (false: only their lines count)");
  p.add("consistent_vertex_ordering", &GreedyProjectionOptions::consistent_vertex_ordering, "",
        "Wind every triangle counter-clockwise about its corners' normals");
  return detail::cloud_to_mesh(
      "surface.greedy_projection",
      "Greedy projection triangulation (PCL's GP3): the mesh grows along its fringe, each point "
      "fanning triangles to its neighbours projected on its tangent plane (needs normals)",
      std::move(p), [](const PointCloud& c, const GreedyProjectionOptions& o, StageContext& ctx) {
        GreedyProjectionResult r = greedy_projection(c, o, ctx.progress);
        if (r.mesh.triangles.empty()) {
          detail::warn(ctx,
                       "no triangle: no point had two neighbours within the limits (check "
                       "search_radius and mu)");
        }
        ctx.progress.update(1, std::to_string(r.mesh.triangles.size()) + " triangles, " +
                                   std::to_string(r.boundary_edges) + " border edges, " +
                                   std::to_string(r.free) + " points unused");
        return std::move(r.mesh);
      });
}

}  // namespace

void register_surface_stages(StageRegistry& r) {
  r.add(ball_pivoting_stage());
  r.add(greedy_projection_stage());
  r.add(poisson_stage());
  r.add(organized_mesh_stage());
}

}  // namespace cloudforge::pipeline
