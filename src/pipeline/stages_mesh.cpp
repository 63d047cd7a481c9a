// Mesh processing stages: a mesh in, a mesh out (simplification, cleaning, smoothing).
#include <string>

#include "cloudforge/mesh/clean.hpp"
#include "cloudforge/mesh/color_transfer.hpp"
#include "cloudforge/mesh/components.hpp"
#include "cloudforge/mesh/fill_holes.hpp"
#include "cloudforge/mesh/simplify_clustering.hpp"
#include "cloudforge/mesh/simplify_quadric.hpp"
#include "cloudforge/mesh/smooth.hpp"
#include "cloudforge/mesh/trim_to_points.hpp"
#include "cloudforge/pipeline/registry.hpp"
#include "pipeline/stage_helpers.hpp"

namespace cloudforge::pipeline {
namespace {

void report(StageContext& ctx, const TriangleMesh& m, const std::string& more = "") {
  if (m.triangles.empty()) detail::warn(ctx, "the result has no faces");
  ctx.progress.update(1, std::to_string(m.triangles.size()) + " triangles, " +
                             std::to_string(m.vertices.size()) + " vertices" + more);
}

StageDefinition simplify_quadric_stage() {
  StageParams<QuadricSimplifyOptions> p;
  p.add("target_faces", &QuadricSimplifyOptions::target_faces, "faces",
        "Faces to keep (0 = target_ratio of the input's)");
  p.add("target_ratio", &QuadricSimplifyOptions::target_ratio, "",
        "Share of the faces kept when target_faces is 0")
      .above(0)
      .at_most(1);
  p.add("boundary_weight", &QuadricSimplifyOptions::boundary_weight, "",
        "Weight of the planes that hold open borders in place (0 = off)")
      .at_least(0);
  p.add("max_normal_change_deg", &QuadricSimplifyOptions::max_normal_change_deg, "deg",
        "A collapse that turns a face's normal by more is refused")
      .above(0)
      .at_most(180);
  p.add("min_triangle_quality", &QuadricSimplifyOptions::min_triangle_quality, "",
        "A collapse leaving a face thinner than this (1 = equilateral) and worse is refused")
      .at_least(0)
      .below(1);
  return detail::mesh_filter(
      "mesh.simplify_quadric",
      "Quadric edge collapse (Garland-Heckbert) to a face count, borders and normals guarded, "
      "vertex attributes carried",
      std::move(p), [](const TriangleMesh& m, const QuadricSimplifyOptions& o, StageContext& ctx) {
        QuadricSimplifyResult r = simplify_quadric(m, o);
        if (!r.target_reached) {
          detail::warn(ctx, "stopped at " + std::to_string(r.mesh.triangles.size()) +
                                " faces: no collapse left that keeps the surface valid");
        }
        report(ctx, r.mesh);
        return std::move(r.mesh);
      });
}

StageDefinition clean_stage() {
  StageParams<CleanMeshOptions> p;
  p.add("merge_distance", &CleanMeshOptions::merge_distance, "m",
        "Vertices this close are merged (0 = only equal positions)")
      .at_least(0);
  p.add("remove_degenerate_faces", &CleanMeshOptions::remove_degenerate_faces, "",
        "Remove faces with a repeated corner or zero area");
  p.add("remove_duplicate_faces", &CleanMeshOptions::remove_duplicate_faces, "",
        "Remove faces on the same three vertices");
  return detail::mesh_filter(
      "mesh.clean",
      "Merge duplicate vertices, remove degenerate, duplicate faces and unused vertices; reports "
      "non-manifold edges and vertices",
      std::move(p), [](const TriangleMesh& m, const CleanMeshOptions& o, StageContext& ctx) {
        CleanMeshResult r = clean_mesh(m, o);
        if (!r.non_manifold_edges.empty() || !r.non_manifold_vertices.empty()) {
          detail::warn(ctx, std::to_string(r.non_manifold_edges.size()) +
                                " non-manifold edges and " +
                                std::to_string(r.non_manifold_vertices.size()) +
                                " non-manifold vertices left as they are");
        }
        report(ctx, r.mesh);
        return std::move(r.mesh);
      });
}

StageDefinition components_stage() {
  StageParams<RemoveComponentsOptions> p;
  p.add("min_faces", &RemoveComponentsOptions::min_faces, "faces",
        "Connected parts with fewer faces are removed");
  p.add("min_area", &RemoveComponentsOptions::min_area, "m^2",
        "Connected parts with less area are removed")
      .at_least(0);
  p.add("min_area_fraction", &RemoveComponentsOptions::min_area_fraction, "",
        "Connected parts with less than this share of the largest one's area are removed (0 = "
        "off)")
      .at_least(0)
      .at_most(1);
  return detail::mesh_filter(
      "mesh.remove_small_components", "Remove the small connected parts of a mesh (floaters)",
      std::move(p), [](const TriangleMesh& m, const RemoveComponentsOptions& o, StageContext& ctx) {
        RemoveComponentsResult r = remove_small_components(m, o);
        report(ctx, r.mesh, ", " + std::to_string(r.components_removed) + " parts removed");
        return std::move(r.mesh);
      });
}

StageDefinition taubin_stage() {
  StageParams<TaubinOptions> p;
  p.add("lambda", &TaubinOptions::lambda, "", "Shrinking step").above(0).at_most(1);
  p.add("mu", &TaubinOptions::mu, "", "Inflating step, |mu| > lambda (0 = Laplacian only)")
      .at_least(-1)
      .at_most(0);
  p.add("iterations", &TaubinOptions::iterations, "", "Pairs of steps").at_most(100000);
  p.add("pin_boundary", &TaubinOptions::pin_boundary, "", "Vertices on open borders stay put");
  return detail::mesh_filter(
      "mesh.smooth_taubin", "Taubin smoothing: removes noise without shrinking the surface",
      std::move(p), [](const TriangleMesh& m, const TaubinOptions& o, StageContext& ctx) {
        TriangleMesh out = smooth_taubin(m, o);
        report(ctx, out);
        return out;
      });
}

StageDefinition clustering_stage() {
  StageParams<VertexClusteringOptions> p;
  p.add("voxel_size", &VertexClusteringOptions::voxel_size, "m", "Edge of the cubic cells")
      .above(0);
  return detail::mesh_filter(
      "mesh.simplify_clustering",
      "Vertex clustering: one vertex per occupied cell (placed by the cell's quadric)",
      std::move(p), [](const TriangleMesh& m, const VertexClusteringOptions& o, StageContext& ctx) {
        VertexClusteringResult r = simplify_vertex_clustering(m, o);
        report(ctx, r.mesh);
        return std::move(r.mesh);
      });
}

StageDefinition fill_holes_stage() {
  StageParams<FillHolesOptions> p;
  p.add("max_edges", &FillHolesOptions::max_edges, "edges",
        "Border loops of at most this many edges are closed; longer ones stay open")
      .at_least(3);
  return detail::mesh_filter(
      "mesh.fill_holes",
      "Close small holes (border loops up to max_edges) with triangles, no new vertices",
      std::move(p), [](const TriangleMesh& m, const FillHolesOptions& o, StageContext& ctx) {
        FillHolesResult r = fill_small_holes(m, o);
        report(ctx, r.mesh,
               ", " + std::to_string(r.filled) + " holes filled, " + std::to_string(r.left_open) +
                   " left open");
        return std::move(r.mesh);
      });
}

StageDefinition color_from_cloud_stage() {
  using Transfer = ColorTransferOptions;
  StageParams<Transfer> p;
  p.add("k", &Transfer::k, "points", "Cloud points blended per vertex").in(1, 1000);
  p.add("max_distance", &Transfer::max_distance, "m",
        "Vertices farther than this from every point stay grey (0 = no limit)")
      .at_least(0);
  StageDefinition s = detail::bound_stage(
      "mesh.color_from_cloud",
      "Per-vertex colours from a coloured cloud (the points a mesh was reconstructed from): "
      "each vertex blends its k nearest points' colours by distance",
      std::move(p), [](const std::vector<Data>& in, const Transfer& o, StageContext& ctx) {
        TriangleMesh mesh = *in.at(0).mesh;
        if (!in.at(1).cloud->has_colors()) {
          // A general pipeline meets uncoloured scans too: say so rather than fail the run.
          detail::warn(ctx, "the cloud has no colours: the mesh is left uncoloured");
          return Data::of(std::move(mesh));
        }
        const ColorTransferResult r = transfer_vertex_colors(mesh, *in.at(1).cloud, o);
        if (r.too_far > 0) {
          detail::warn(ctx, std::to_string(r.too_far) + " of " +
                                std::to_string(mesh.vertices.size()) +
                                " vertices are farther than max_distance from every point: grey");
        }
        report(ctx, mesh, ", " + std::to_string(r.colored) + " vertices coloured");
        return Data::of(std::move(mesh));
      });
  s.inputs = {{"in", kMesh, false}, {"colors", kPointCloud, false}};
  s.output = kMesh;
  s.adds_attributes = {"colors"};
  return s;
}

StageDefinition trim_to_cloud_stage() {
  StageParams<TrimToPointsOptions> p;
  p.add("max_distance", &TrimToPointsOptions::max_distance, "m",
        "A corner farther than this from every point of the cloud is invented surface")
      .above(0);
  p.add("min_near_corners", &TrimToPointsOptions::min_near_corners, "",
        "Corners of a kept face that must be near the cloud")
      .in(1, 3);
  StageDefinition s = detail::bound_stage(
      "mesh.trim_to_cloud",
      "Remove the faces far from the cloud a mesh was reconstructed from (Poisson's lips past "
      "the data's open borders)",
      std::move(p),
      [](const std::vector<Data>& in, const TrimToPointsOptions& o, StageContext& ctx) {
        TrimToPointsResult r = trim_to_points(*in.at(0).mesh, *in.at(1).cloud, o);
        report(ctx, r.mesh, ", " + std::to_string(r.removed_faces) + " faces removed");
        return Data::of(std::move(r.mesh));
      });
  s.inputs = {{"in", kMesh, false}, {"cloud", kPointCloud, false}};
  s.output = kMesh;
  return s;
}

}  // namespace

void register_mesh_stages(StageRegistry& r) {
  r.add(fill_holes_stage());
  r.add(simplify_quadric_stage());
  r.add(clean_stage());
  r.add(components_stage());
  r.add(taubin_stage());
  r.add(clustering_stage());
  r.add(color_from_cloud_stage());
  r.add(trim_to_cloud_stage());
}

}  // namespace cloudforge::pipeline
