// One test over the whole registry: every stage's reported defaults are its options struct's,
// every choice name round-trips through the bound field, and every stage run on a small real
// cloud gives what the direct library call with the same options gives.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <sstream>

#include <gtest/gtest.h>

#include "cloudforge/core/concatenate.hpp"
#include "cloudforge/core/transform.hpp"
#include "cloudforge/features/boundary.hpp"
#include "cloudforge/features/fpfh.hpp"
#include "cloudforge/features/integral_normals.hpp"
#include "cloudforge/features/normals.hpp"
#include "cloudforge/features/pfh.hpp"
#include "cloudforge/features/principal_curvatures.hpp"
#include "cloudforge/filters/adaptive_octree.hpp"
#include "cloudforge/filters/crop.hpp"
#include "cloudforge/filters/organized_depth.hpp"
#include "cloudforge/filters/outliers.hpp"
#include "cloudforge/filters/pass_through.hpp"
#include "cloudforge/filters/sampling.hpp"
#include "cloudforge/filters/voxel_grid.hpp"
#include "cloudforge/io/image/image_io.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/io/poses.hpp"
#include "cloudforge/mesh/clean.hpp"
#include "cloudforge/mesh/color_transfer.hpp"
#include "cloudforge/mesh/components.hpp"
#include "cloudforge/mesh/fill_holes.hpp"
#include "cloudforge/mesh/simplify_clustering.hpp"
#include "cloudforge/mesh/simplify_quadric.hpp"
#include "cloudforge/mesh/smooth.hpp"
#include "cloudforge/mesh/trim_to_points.hpp"
#include "cloudforge/pipeline/registry.hpp"
#include "cloudforge/registration/merge_scans.hpp"
#include "cloudforge/registration/register_pair.hpp"
#include "cloudforge/rgbd/frame_texture.hpp"
#include "cloudforge/rgbd/fusion.hpp"
#include "cloudforge/rgbd/intrinsics.hpp"
#include "cloudforge/rgbd/rasterize.hpp"
#include "cloudforge/rgbd/rgbd_to_cloud.hpp"
#include "cloudforge/search/kdtree.hpp"
#include "cloudforge/segmentation/dbscan.hpp"
#include "cloudforge/segmentation/euclidean_clusters.hpp"
#include "cloudforge/segmentation/organized_planes.hpp"
#include "cloudforge/segmentation/polygonal_prism.hpp"
#include "cloudforge/segmentation/region_growing.hpp"
#include "cloudforge/segmentation/sample_consensus.hpp"
#include "cloudforge/segmentation/segment_differences.hpp"
#include "cloudforge/segmentation/supervoxels.hpp"
#include "cloudforge/surface/ball_pivoting.hpp"
#include "cloudforge/surface/delaunay_2d5.hpp"
#include "cloudforge/surface/greedy_projection.hpp"
#include "cloudforge/surface/hulls.hpp"
#include "cloudforge/surface/organized_mesh.hpp"
#include "cloudforge/surface/poisson.hpp"
#include "cloudforge/synth/range_scanner.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

using pipeline::Data;
using pipeline::ParamSpec;
using pipeline::ParamType;
using pipeline::ParamValues;
using pipeline::StageDefinition;
using pipeline::StageRegistry;
using json = nlohmann::json;

const StageRegistry& registry() {
  return StageRegistry::builtin();
}

// A value each required parameter can take, so a stage's defaults can be filled in.
json required_value(const ParamSpec& p) {
  if (p.type == ParamType::Points3) return json::parse("[[0,0,0],[1,0,0],[0,1,0]]");
  if (p.type == ParamType::Number) return p.min.value_or(0) + 1;
  return "some.pcd";  // paths
}

json defaults_of(const StageDefinition& s) {
  json v = json::object();
  for (const ParamSpec& p : s.params) v[p.name] = p.required ? required_value(p) : p.default_value;
  return v;
}

TEST(StageRegistry, ReportedDefaultsAreTheOptionsStructs) {
  for (const StageDefinition* s : registry().all()) {
    if (s->params.empty()) continue;
    ASSERT_TRUE(s->bound_fields) << s->name << " declares parameters not bound to options";
    // Nothing given: the options struct's own defaults, read back through each binding.
    const json from_struct = s->bound_fields(json::object());
    for (const ParamSpec& p : s->params) {
      if (p.required) continue;
      EXPECT_EQ(from_struct.at(p.name), p.default_value) << s->name << "." << p.name;
      EXPECT_FALSE(p.check(p.default_value))
          << s->name << "." << p.name << ": default out of range";
    }
  }
}

// The same, against the library's structs read here directly rather than through the bindings:
// a parameter bound to the wrong field, or a stage default that differs from the library's,
// fails this where the read-back above would agree with itself.
TEST(StageRegistry, ReportedDefaultsMatchTheLibraryStructsReadDirectly) {
  auto reported = [](const std::string& stage, const std::string& param) {
    return registry().find(stage)->param(param)->default_value;
  };
  auto as_float = [](float v) { return pipeline::float_json(v); };
  const VoxelGridOptions voxel;
  EXPECT_EQ(reported("filters.voxel", "voxel_size"), as_float(voxel.voxel_size));
  EXPECT_EQ(reported("filters.voxel", "min_points"), voxel.min_points_per_voxel);
  const StatisticalOutlierOptions sor;
  EXPECT_EQ(reported("filters.statistical_outlier", "k"), sor.k);
  EXPECT_EQ(reported("filters.statistical_outlier", "std_ratio"), sor.std_ratio);
  const RadiusOutlierOptions ror;
  EXPECT_EQ(reported("filters.radius_outlier", "radius"), ror.radius);
  EXPECT_EQ(reported("filters.radius_outlier", "min_neighbors"), ror.min_neighbors);
  const NormalOptions normals;
  EXPECT_EQ(reported("features.normals", "k"), normals.neighborhood.k);
  EXPECT_EQ(reported("features.normals", "radius"), as_float(normals.neighborhood.radius));
  EXPECT_EQ(reported("features.normals", "mst_k"), normals.mst_k);
  EXPECT_EQ(reported("features.normals", "refine_iterations"), normals.refine_iterations);
  const FpfhOptions fpfh;
  EXPECT_EQ(reported("features.fpfh", "radius"), as_float(fpfh.neighborhood.radius));
  EXPECT_EQ(reported("features.boundary", "angle_threshold"), BoundaryOptions{}.angle_threshold);
  const RangeScanOptions scan;
  EXPECT_EQ(reported("synth.range_scan", "width"), scan.width);
  EXPECT_EQ(reported("synth.range_scan", "height"), scan.height);
  EXPECT_EQ(reported("synth.range_scan", "fov"), scan.horizontal_fov_deg);
  EXPECT_EQ(reported("synth.range_scan", "noise"), scan.noise_sigma);
  EXPECT_EQ(reported("synth.range_scan", "seed"), scan.seed);
  EXPECT_EQ(reported("filters.median_depth", "window"), MedianDepthOptions{}.window);
  EXPECT_EQ(reported("filters.bilateral_depth", "sigma_spatial"),
            BilateralDepthOptions{}.sigma_spatial);
  EXPECT_EQ(reported("filters.adaptive_octree", "tau"), AdaptiveOctreeOptions{}.tau);
  EXPECT_EQ(reported("filters.random", "count"), RandomSamplingOptions{}.count);
}

TEST(StageRegistry, EveryParameterValueRoundTripsThroughItsField) {
  for (const StageDefinition* s : registry().all()) {
    if (s->params.empty()) continue;
    const json defaults = defaults_of(*s);
    EXPECT_EQ(s->bound_fields(defaults), defaults) << s->name;
    for (const ParamSpec& p : s->params) {
      for (const std::string& choice : p.choices) {
        json v = defaults;
        v[p.name] = choice;
        EXPECT_EQ(s->bound_fields(v).at(p.name), choice) << s->name << "." << p.name;
      }
    }
  }
}

TEST(StageRegistry, EveryMatrixParameterRefusesANonRigidTransform) {
  const json scaled = json::parse("[2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]");
  const json mirrored = json::parse("[-1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]");
  const json projective = json::parse("[1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0.5,1]");
  const json nearly = json::parse("[1,0.00001,0,0, -0.00001,1,0,0, 0,0,1,0, 0,0,0,1]");
  std::size_t matrices = 0;
  for (const StageDefinition* s : registry().all()) {
    for (const ParamSpec& p : s->params) {
      if (p.type != ParamType::Matrix4) continue;
      ++matrices;
      EXPECT_TRUE(p.check(scaled)) << s->name;
      EXPECT_TRUE(p.check(mirrored)) << s->name;
      EXPECT_TRUE(p.check(projective)) << s->name;
      EXPECT_FALSE(p.check(nearly)) << s->name;  // within 1e-4 of orthonormal
    }
  }
  EXPECT_GE(matrices, 2u);  // filters.crop's pose and filters.transform's matrix
}

// --- every stage against its library call --------------------------------------------------

struct Inputs {
  PointCloud cloud;         // real, unorganized (the Stanford bunny scan)
  PointCloud with_normals;  // the same with PCA normals
  PointCloud organized;     // a 160x120 window of a real RGB-D frame
  TriangleMesh mesh;        // a real mesh
  test::TempDir dir;
};

// A w x h window of an organized cloud at (x0, y0), still organized.
PointCloud window(const PointCloud& c, std::uint32_t x0, std::uint32_t y0, std::uint32_t w,
                  std::uint32_t h) {
  std::vector<std::size_t> rows;
  for (std::uint32_t y = y0; y < y0 + h; ++y) {
    for (std::uint32_t x = x0; x < x0 + w; ++x) rows.push_back(std::size_t{y} * c.width + x);
  }
  PointCloud out = c.select(rows);
  out.width = w;
  out.height = h;
  return out;
}

// Runs stage `name` with `given` (the rest defaulted) on `in`, after checking the values pass
// validation as a pipeline would.
Data run_stage(const std::string& name, const json& given, const std::vector<Data>& in) {
  const StageDefinition* s = registry().find(name);
  json values = given;
  for (const ParamSpec& p : s->params) {
    if (!values.contains(p.name)) values[p.name] = p.default_value;
    EXPECT_FALSE(p.check(values[p.name])) << name << "." << p.name << " = " << values[p.name];
  }
  if (s->check) {
    EXPECT_TRUE(s->check(ParamValues(values)).empty()) << name;
  }
  pipeline::StageContext ctx;
  return s->run(in, ParamValues(values), ctx);
}

std::string bytes_of(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// One stage's check: run it and the direct call, and compare.
using StageCheck = std::function<void(Inputs&)>;

void expect_same(const Data& got, const PointCloud& want, const std::string& name) {
  ASSERT_TRUE(got.cloud) << name;
  EXPECT_TRUE(got.cloud->identical_to(want)) << name;
}

// The registration stages: the pair of bun0 and a moved copy (a known motion), and a pose file.
void add_registration_checks(std::map<std::string, StageCheck>& m) {
  const auto moved = [](const PointCloud& c) {
    PointCloud out = c;
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = Eigen::AngleAxisd(0.2, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
    t.translation() = Eigen::Vector3d(0.01, -0.02, 0.005);
    transform_in_place(out, t);
    return out;
  };
  const auto aligned = [](const PointCloud& c, const PairRegistration& r) {
    PointCloud out = c;
    transform_in_place(out, r.transform);
    return out;
  };
  m["registration.icp"] = [moved, aligned](Inputs& in) {
    const PointCloud source = moved(in.cloud);
    expect_same(
        run_stage("registration.icp", json::object(), {Data::of(source), Data::of(in.cloud)}),
        aligned(source, register_pair(source, in.cloud, {.initial = SimilarityTransform{}})),
        "registration.icp");
  };
  m["registration.global"] = [moved, aligned](Inputs& in) {
    const PointCloud source = moved(in.cloud);
    expect_same(
        run_stage("registration.global", {{"seed", 3}}, {Data::of(source), Data::of(in.cloud)}),
        aligned(source, register_pair(source, in.cloud, {.seed = 3})), "registration.global");
  };
  m["registration.multiway"] = [moved](Inputs& in) {
    const std::vector<PointCloud> scans = {moved(in.cloud), in.cloud};
    expect_same(run_stage("registration.multiway", json::object(),
                          {Data::of(scans[0]), Data::of(scans[1])}),
                merge_scans(scans).model, "registration.multiway");
  };
  m["registration.apply"] = [](Inputs& in) {
    const std::string file = in.dir.file("poses.json");
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = Eigen::Vector3d(1, 2, 3);
    const std::vector<ScanPose> poses = {{"a", Eigen::Isometry3d::Identity()}, {"b", pose}};
    write_pose_json(file, poses);
    PointCloud want = in.cloud;
    transform_in_place(want, pose);
    expect_same(
        run_stage("registration.apply", {{"poses", file}, {"scan", "b"}}, {Data::of(in.cloud)}),
        want, "registration.apply");
  };
}

void expect_same_mesh(const Data& got, const TriangleMesh& want, const std::string& name) {
  ASSERT_TRUE(got.mesh) << name;
  EXPECT_FALSE(want.triangles.empty()) << name;
  EXPECT_EQ(got.mesh->triangles, want.triangles) << name;
  EXPECT_EQ(got.mesh->vertices, want.vertices) << name;
}

// The mesh stages on the real mesh: the same mesh as the direct call with the same options.
void add_mesh_checks(std::map<std::string, StageCheck>& m) {
  m["mesh.simplify_quadric"] = [](Inputs& in) {
    expect_same_mesh(
        run_stage("mesh.simplify_quadric", {{"target_ratio", 0.3}}, {Data::of(in.mesh)}),
        simplify_quadric(in.mesh, {.target_ratio = 0.3}).mesh, "mesh.simplify_quadric");
  };
  m["mesh.fill_holes"] = [](Inputs& in) {
    TriangleMesh holed = in.mesh;
    holed.triangles.erase(holed.triangles.begin());
    expect_same_mesh(run_stage("mesh.fill_holes", {{"max_edges", 5}}, {Data::of(holed)}),
                     fill_small_holes(holed, {.max_edges = 5}).mesh, "mesh.fill_holes");
  };
  m["mesh.clean"] = [](Inputs& in) {
    expect_same_mesh(run_stage("mesh.clean", {{"merge_distance", 1e-4}}, {Data::of(in.mesh)}),
                     clean_mesh(in.mesh, {.merge_distance = 1e-4}).mesh, "mesh.clean");
  };
  m["mesh.remove_small_components"] = [](Inputs& in) {
    expect_same_mesh(
        run_stage("mesh.remove_small_components", {{"min_faces", 2}}, {Data::of(in.mesh)}),
        remove_small_components(in.mesh, {.min_faces = 2}).mesh, "mesh.remove_small_components");
  };
  m["mesh.smooth_taubin"] = [](Inputs& in) {
    expect_same_mesh(run_stage("mesh.smooth_taubin", {{"iterations", 3}}, {Data::of(in.mesh)}),
                     smooth_taubin(in.mesh, {.iterations = 3}), "mesh.smooth_taubin");
  };
  m["mesh.color_from_cloud"] = [](Inputs& in) {
    PointCloud colored = in.mesh.to_point_cloud();
    colored.colors.assign(colored.size(), Rgb8{10, 200, 30});
    TriangleMesh want = in.mesh;
    transfer_vertex_colors(want, colored, {.k = 3});
    EXPECT_EQ(want.vertex_colors.front(), (Rgb8{10, 200, 30}));
    expect_same_mesh(
        run_stage("mesh.color_from_cloud", {{"k", 3}}, {Data::of(in.mesh), Data::of(colored)}),
        want, "mesh.color_from_cloud");
  };
  m["mesh.trim_to_cloud"] = [](Inputs& in) {
    const PointCloud corner = in.mesh.to_point_cloud().select(std::vector<std::size_t>{0});
    const TrimToPointsResult want =
        trim_to_points(in.mesh, corner, {.max_distance = 0.5, .min_near_corners = 1});
    EXPECT_GT(want.removed_faces, 0u);
    EXPECT_FALSE(want.mesh.triangles.empty());
    expect_same_mesh(
        run_stage("mesh.trim_to_cloud", {{"max_distance", 0.5}, {"min_near_corners", 1}},
                  {Data::of(in.mesh), Data::of(corner)}),
        want.mesh, "mesh.trim_to_cloud");
  };
  m["mesh.simplify_clustering"] = [](Inputs& in) {
    expect_same_mesh(
        run_stage("mesh.simplify_clustering", {{"voxel_size", 0.01}}, {Data::of(in.mesh)}),
        simplify_vertex_clustering(in.mesh, {.voxel_size = 0.01}).mesh, "mesh.simplify_clustering");
  };
}

// The surface stages: a mesh from the cloud with normals, the same triangles as the direct call.
void add_surface_checks(std::map<std::string, StageCheck>& m) {
  m["surface.organized_fast_mesh"] = [](Inputs& in) {
    expect_same_mesh(run_stage("surface.organized_fast_mesh", {{"max_edge_length", 0.05}},
                               {Data::of(in.organized)}),
                     organized_fast_mesh(in.organized, {.max_edge_length = 0.05}).mesh,
                     "surface.organized_fast_mesh");
  };
  m["surface.ball_pivoting"] = [](Inputs& in) {
    const Data got =
        run_stage("surface.ball_pivoting", {{"balls", 2}}, {Data::of(in.with_normals)});
    ASSERT_TRUE(got.mesh);
    const TriangleMesh want = ball_pivoting(in.with_normals, {.auto_balls = 2}).mesh;
    EXPECT_FALSE(want.triangles.empty());
    EXPECT_EQ(got.mesh->triangles, want.triangles);
    EXPECT_EQ(got.mesh->vertices, want.vertices);
  };
  m["surface.poisson"] = [](Inputs& in) {
    expect_same_mesh(
        run_stage("surface.poisson", {{"depth", 6}, {"trim", 0.1}}, {Data::of(in.with_normals)}),
        poisson_reconstruction(in.with_normals, {.depth = 6, .trim = 0.1}).mesh, "surface.poisson");
  };
  m["surface.greedy_projection"] = [](Inputs& in) {
    const Data got =
        run_stage("surface.greedy_projection", {{"mu", 3.0}}, {Data::of(in.with_normals)});
    ASSERT_TRUE(got.mesh);
    const TriangleMesh want = greedy_projection(in.with_normals, {.mu = 3.0}).mesh;
    EXPECT_FALSE(want.triangles.empty());
    EXPECT_EQ(got.mesh->triangles, want.triangles);
  };
}

// The hull stages: Qhull's meshes of the sample cloud, the same as the direct calls.
void add_hull_checks(std::map<std::string, StageCheck>& m) {
  m["surface.convex_hull"] = [](Inputs& in) {
    expect_same_mesh(run_stage("surface.convex_hull", {}, {Data::of(in.cloud)}),
                     convex_hull(in.cloud).mesh, "surface.convex_hull");
  };
  m["surface.alpha_hull"] = [](Inputs& in) {
    expect_same_mesh(run_stage("surface.alpha_hull", {{"alpha", 0.05}, {"include_sheets", true}},
                               {Data::of(in.cloud)}),
                     alpha_hull(in.cloud, {.alpha = 0.05, .include_sheets = true}).mesh,
                     "surface.alpha_hull");
  };
  m["surface.delaunay_2d5"] = [](Inputs& in) {
    expect_same_mesh(
        run_stage("surface.delaunay_2d5", {{"up", "y"}, {"max_edge_length", 0.02}},
                  {Data::of(in.cloud)}),
        delaunay_2d5(in.cloud, {.up = Eigen::Vector3d::UnitY(), .max_edge_length = 0.02}).mesh,
        "surface.delaunay_2d5");
  };
}

// The two-cloud segmentation stages: the bunny over a square base below it (the prism), and the
// bunny against its own half (the differences); the kept points are the library's indices.
void add_two_cloud_segmentation_checks(std::map<std::string, StageCheck>& m) {
  m["segmentation.polygonal_prism"] = [](Inputs& in) {
    Eigen::Vector3f lo = in.cloud.points[0], hi = lo;
    for (const auto& q : in.cloud.points) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
    PointCloud base;
    for (const auto& [x, y] : {std::pair{lo.x(), lo.y()},
                               {hi.x(), lo.y()},
                               {hi.x(), hi.y()},
                               {lo.x(), hi.y()},
                               {0.5f * (lo.x() + hi.x()), lo.y()}}) {
      base.points.push_back({x, y, lo.z() - 0.01f});
    }
    PolygonalPrismOptions o{.convex_hull = true, .height_min = 0.02, .height_max = 0.04};
    o.polygon = base.points;
    const PolygonalPrismResult want = estimate_polygonal_prism(in.cloud, o);
    EXPECT_FALSE(want.indices.empty());
    EXPECT_LT(want.indices.size(), in.cloud.size());
    const json given = {{"height_min", 0.02}, {"height_max", 0.04}};
    expect_same(
        run_stage("segmentation.polygonal_prism", given, {Data::of(in.cloud), Data::of(base)}),
        in.cloud.select(want.indices), "inside");
    json outside = given;
    outside["output"] = "outside";
    EXPECT_EQ(
        run_stage("segmentation.polygonal_prism", outside, {Data::of(in.cloud), Data::of(base)})
            .cloud->size(),
        in.cloud.size() - want.indices.size());
  };
  m["segmentation.segment_differences"] = [](Inputs& in) {
    std::vector<std::size_t> left;
    float mid = 0;
    for (const auto& q : in.cloud.points) mid += q.x() / static_cast<float>(in.cloud.size());
    for (std::size_t i = 0; i < in.cloud.size(); ++i) {
      if (in.cloud.points[i].x() < mid) left.push_back(i);
    }
    const PointCloud reference = in.cloud.select(left);
    const SegmentDifferencesResult want =
        estimate_segment_differences(in.cloud, reference, {.distance = 0.002});
    EXPECT_GT(want.indices.size(), in.cloud.size() / 4);
    expect_same(run_stage("segmentation.segment_differences", {{"distance", 0.002}},
                          {Data::of(in.cloud), Data::of(reference)}),
                in.cloud.select(want.indices), "different");
  };
}

// The segmentation stages: the library's labels as the field, or its inliers kept.
void add_segmentation_checks(std::map<std::string, StageCheck>& m) {
  const auto field = [](const Data& d, const std::string& name) {
    const Attribute* a = d.cloud ? d.cloud->extra.find(name) : nullptr;
    std::vector<std::int32_t> v;
    if (a == nullptr) return v;
    v.resize(a->bytes.size() / sizeof(std::int32_t));
    std::memcpy(v.data(), a->bytes.data(), a->bytes.size());
    return v;
  };
  m["segmentation.sac"] = [field](Inputs& in) {
    const SacResult want = estimate_sample_consensus(in.cloud, {.distance_threshold = 0.005});
    const std::vector<std::int32_t> labels =
        field(run_stage("segmentation.sac", {{"distance_threshold", 0.005}}, {Data::of(in.cloud)}),
              "segment_id");
    ASSERT_EQ(labels.size(), in.cloud.size());
    std::vector<std::size_t> got;
    for (std::size_t i = 0; i < labels.size(); ++i) {
      if (labels[i] == 0) got.push_back(i);
    }
    EXPECT_FALSE(want.inliers.empty());
    EXPECT_EQ(got, want.inliers);
    const Data kept =
        run_stage("segmentation.sac", {{"distance_threshold", 0.005}, {"output", "inliers"}},
                  {Data::of(in.cloud)});
    EXPECT_EQ(kept.cloud->size(), want.inliers.size());
  };
  m["segmentation.euclidean_clusters"] = [field](Inputs& in) {
    const Clusters want = estimate_euclidean_clusters(in.cloud, {.tolerance = 0.005});
    EXPECT_GT(want.size(), 0u);
    EXPECT_EQ(field(run_stage("segmentation.euclidean_clusters", {{"tolerance", 0.005}},
                              {Data::of(in.cloud)}),
                    "cluster_id"),
              want.labels);
  };
  m["segmentation.dbscan"] = [field](Inputs& in) {
    const Clusters want = estimate_dbscan(in.cloud, {.eps = 0.005, .min_points = 5});
    EXPECT_GT(want.size(), 0u);
    EXPECT_EQ(field(run_stage("segmentation.dbscan", {{"eps", 0.005}, {"min_points", 5}},
                              {Data::of(in.cloud)}),
                    "cluster_id"),
              want.labels);
  };
  m["segmentation.region_growing"] = [field](Inputs& in) {
    const Clusters want = estimate_region_growing(in.with_normals, {.k = 15});
    EXPECT_GT(want.size(), 0u);
    EXPECT_EQ(
        field(run_stage("segmentation.region_growing", {{"k", 15}}, {Data::of(in.with_normals)}),
              "segment_id"),
        want.labels);
  };
  m["segmentation.color_region_growing"] = [field](Inputs& in) {
    const Clusters want = estimate_color_region_growing(in.organized, {.min_cluster_size = 50});
    EXPECT_GT(want.size(), 1u);
    EXPECT_EQ(field(run_stage("segmentation.color_region_growing", {{"min_cluster_size", 50}},
                              {Data::of(in.organized)}),
                    "segment_id"),
              want.labels);
  };
  m["segmentation.supervoxels"] = [field](Inputs& in) {
    const SupervoxelOptions o{.voxel_resolution = 0.002, .seed_resolution = 0.02};
    const Supervoxels want = estimate_supervoxels(in.cloud, o);
    EXPECT_GT(want.size(), 5u);
    EXPECT_EQ(field(run_stage("segmentation.supervoxels",
                              {{"voxel_resolution", 0.002}, {"seed_resolution", 0.02}},
                              {Data::of(in.cloud)}),
                    "supervoxel_id"),
              want.clusters.labels);
  };
  m["segmentation.organized_planes"] = [field](Inputs& in) {
    const OrganizedPlanesResult want = segment_organized_planes(in.organized, {.min_inliers = 300});
    EXPECT_FALSE(want.planes.empty());
    const Data got = run_stage("segmentation.organized_planes", {{"min_inliers", 300}},
                               {Data::of(in.organized)});
    EXPECT_EQ(got.cloud->width, in.organized.width);
    EXPECT_EQ(field(got, "segment_id"), want.labels);
  };
  add_two_cloud_segmentation_checks(m);
}

// The organized window with the grabber's viewpoint (a half turn about x) dropped: its z is then
// the depth the sensor measured.
PointCloud sensor_frame(const Inputs& in) {
  PointCloud c = in.organized;
  c.sensor_pose = Eigen::Isometry3f::Identity();
  return c;
}

// The depth image of the sensor-frame window: every valid point kept.
Image window_depth(const Inputs& in) {
  const Image depth = cloud_to_depth_image(sensor_frame(in));
  std::size_t valid = 0;
  for (std::uint32_t v = 0; v < depth.height; ++v) {
    for (std::uint32_t u = 0; u < depth.width; ++u) valid += depth.at<std::uint16_t>(u, v) > 0;
  }
  EXPECT_GT(valid, depth.width * depth.height / 2);
  return depth;
}

// The RGB-D stages: a depth image of the organized frame's z with PCL's intrinsics file, read
// back as the library reads it; the depth image writer against its library calls.
void add_rgbd_checks(std::map<std::string, StageCheck>& m) {
  m["readers.rgbd"] = [](Inputs& in) {
    const Image depth = window_depth(in);
    write_image(in.dir.file("d.png"), depth);
    test::write_bytes(in.dir.file("k.xml"),
                      "<depth><focal_length_x>525</focal_length_x><focal_length_y>525"
                      "</focal_length_y><principal_point_x>80</principal_point_x>"
                      "<principal_point_y>60</principal_point_y></depth>");
    const RgbdCalibration k = read_rgbd_calibration(in.dir.file("k.xml"), {160, 120});
    const PointCloud want = rgbd_to_cloud(depth, nullptr, k.depth);
    EXPECT_GT(want.size(), 0u);
    expect_same(
        run_stage("readers.rgbd",
                  {{"filename", in.dir.file("d.png")}, {"intrinsics", in.dir.file("k.xml")}}, {}),
        want, "readers.rgbd");
  };
  m["rgbd.fuse"] = [](Inputs& in) {
    const Image depth = window_depth(in);
    for (const char* name : {"f1.png", "f2.png"}) write_image(in.dir.file(name), depth);
    test::write_bytes(in.dir.file("k.xml"),
                      "<depth><focal_length_x>525</focal_length_x><focal_length_y>525"
                      "</focal_length_y><principal_point_x>80</principal_point_x>"
                      "<principal_point_y>60</principal_point_y></depth>");
    const std::vector<Eigen::Isometry3d> poses(2, Eigen::Isometry3d::Identity());
    write_pose_text(in.dir.file("poses.txt"), std::vector<ScanPose>(2));
    const RgbdCalibration k = read_rgbd_calibration(in.dir.file("k.xml"), {160, 120});
    const std::vector<RgbdFrameFiles> frames{{in.dir.file("f1.png"), ""},
                                             {in.dir.file("f2.png"), ""}};
    const RgbdFusion dbg =
        fuse_rgbd_frames(frames, k, poses, {.voxel_length = 0.005, .sdf_trunc = 0.02});
    const TriangleMesh want =
        fuse_rgbd_frames(frames, k, poses, {.voxel_length = 0.005, .sdf_trunc = 0.02})
            .volume.extract_mesh();
    EXPECT_GT(want.triangles.size(), 100u);
    expect_same_mesh(run_stage("rgbd.fuse",
                               {{"depth", in.dir.file("f?.png")},
                                {"intrinsics", in.dir.file("k.xml")},
                                {"poses", in.dir.file("poses.txt")},
                                {"voxel_length", 0.005},
                                {"sdf_trunc", 0.02},
                                {"max_depth", 0}},
                               {}),
                     want, "rgbd.fuse");
  };
  m["rgbd.texture"] = [](Inputs& in) {
    // Two views of the cube, 3 units away, rendered with a colour pattern.
    const PinholeIntrinsics k{
        .width = 160, .height = 120, .fx = 150, .fy = 150, .cx = 79.5, .cy = 59.5};
    std::vector<ScanPose> poses;
    std::vector<RgbdFrameFiles> files;
    std::vector<RgbdFrameReport> frames;
    RenderOptions render;
    render.shader = [](const Eigen::Vector3f& p, std::uint32_t, const Eigen::Vector3f&) {
      return Rgb8{static_cast<std::uint8_t>(128 + 100 * std::sin(9 * p.x())),
                  static_cast<std::uint8_t>(128 + 100 * std::sin(9 * p.y())), 90};
    };
    for (int i = 0; i < 2; ++i) {
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      pose.linear() = Eigen::AngleAxisd(0.5 * i, Eigen::Vector3d::UnitY()).matrix();
      pose.translation() = pose.linear() * Eigen::Vector3d(0, 0, -3);
      const std::string name = in.dir.file("view" + std::to_string(i) + ".png");
      write_image(name, render_rgbd(in.mesh, Camera{k, pose}, render).colour);
      poses.push_back({name, pose});
      files.push_back({"", name});
      frames.push_back({.depth = name, .camera_to_world = pose});
    }
    write_pose_text(in.dir.file("views.txt"), poses);
    test::write_bytes(in.dir.file("cam.xml"),
                      "<rgb><focal_length_x>150</focal_length_x><focal_length_y>150"
                      "</focal_length_y><principal_point_x>79.5</principal_point_x>"
                      "<principal_point_y>59.5</principal_point_y></rgb><depth>"
                      "<focal_length_x>150</focal_length_x><focal_length_y>150</focal_length_y>"
                      "<principal_point_x>79.5</principal_point_x><principal_point_y>59.5"
                      "</principal_point_y></depth>");
    TriangleMesh want = in.mesh;
    const std::optional<Image> atlas = texture_from_frames(want, files, frames, k);
    ASSERT_TRUE(atlas);
    const Data got = run_stage("rgbd.texture",
                               {{"colour", in.dir.file("view?.png")},
                                {"intrinsics", in.dir.file("cam.xml")},
                                {"poses", in.dir.file("views.txt")}},
                               {Data::of(in.mesh)});
    ASSERT_TRUE(got.mesh && got.texture);
    EXPECT_TRUE(got.mesh->identical_to(want));
    EXPECT_EQ(got.texture->data, atlas->data);
  };
  m["writers.depth_image"] = [](Inputs& in) {
    run_stage("writers.depth_image", {{"filename", in.dir.file("w.png")}},
              {Data::of(sensor_frame(in))});
    write_image(in.dir.file("direct.png"), window_depth(in));
    EXPECT_EQ(bytes_of(in.dir.file("w.png")), bytes_of(in.dir.file("direct.png")));
  };
}

std::map<std::string, StageCheck> stage_checks() {
  std::map<std::string, StageCheck> m;
  auto filter = [&m](const std::string& name, json given,
                     std::function<PointCloud(const PointCloud&)> direct,
                     PointCloud Inputs::*input = &Inputs::cloud) {
    m[name] = [=](Inputs& in) {
      const PointCloud& c = in.*input;
      expect_same(run_stage(name, given, {Data::of(c)}), direct(c), name);
    };
  };
  filter("filters.voxel", {{"voxel_size", 0.01}, {"mode", "nearest"}, {"min_points", 2}},
         [](const PointCloud& c) {
           return voxel_downsample(c, {.voxel_size = 0.01f,
                                       .mode = VoxelMode::NearestToCentroid,
                                       .min_points_per_voxel = 2});
         });
  filter("filters.uniform", {{"voxel_size", 0.008}},
         [](const PointCloud& c) { return uniform_sample(c, {.voxel_size = 0.008f}); });
  filter("filters.random", {{"count", 100}, {"seed", 7}},
         [](const PointCloud& c) { return random_sample(c, {.count = 100, .seed = 7}); });
  filter("filters.farthest", {{"count", 50}, {"start_index", 3}}, [](const PointCloud& c) {
    return farthest_point_sample(c, {.count = 50, .start_index = 3});
  });
  filter("filters.every_nth", {{"n", 3}, {"offset", 1}},
         [](const PointCloud& c) { return every_nth(c, {.n = 3, .offset = 1}); });
  filter("filters.adaptive_octree",
         {{"criterion", "surface_variation"},
          {"tau", 0.05},
          {"min_cell_size", 0.005},
          {"min_points", 10}},
         [](const PointCloud& c) {
           return adaptive_octree_sample(c, {.criterion = AdaptiveCriterion::SurfaceVariation,
                                             .tau = 0.05,
                                             .min_cell_size = 0.005f,
                                             .min_points = 10});
         });
  filter("filters.pass_through", {{"field", "y"}, {"min", 0.1}, {"max", 0.15}, {"negative", true}},
         [](const PointCloud& c) {
           return pass_through(c, {.field = "y", .min = 0.1, .max = 0.15, .negative = true});
         });
  // A quarter turn about z and a shift: the pose reader keeps rotation and translation.
  const json pose = json::parse("[0,-1,0,0.01, 1,0,0,0.1, 0,0,1,0, 0,0,0,1]");
  filter("filters.crop",
         {{"min", {-0.05, -0.03, -0.05}}, {"max", {0.05, 0.03, 0.05}}, {"pose", pose}},
         [](const PointCloud& c) {
           Eigen::Isometry3f t = Eigen::Isometry3f::Identity();
           t.linear() << 0, -1, 0, 1, 0, 0, 0, 0, 1;
           t.translation() << 0.01f, 0.1f, 0;
           return crop_box(
               c, {.min = {-0.05f, -0.03f, -0.05f}, .max = {0.05f, 0.03f, 0.05f}, .pose = t});
         });
  filter("filters.crop_prism",
         {{"polygon", {{-0.1, 0.05, 0}, {0.1, 0.05, 0}, {0, 0.2, 0}}},
          {"height_min", -0.02},
          {"height_max", 0.1},
          {"keep_organized", true}},
         [](const PointCloud& c) {
           return crop_prism(c, {.polygon = {{-0.1f, 0.05f, 0}, {0.1f, 0.05f, 0}, {0, 0.2f, 0}},
                                 .height_min = -0.02f,
                                 .height_max = 0.1f,
                                 .keep_organized = true});
         });
  filter("filters.statistical_outlier", {{"k", 10}, {"std_ratio", 0.5}, {"return_removed", true}},
         [](const PointCloud& c) {
           return statistical_outlier_removal(c,
                                              {.k = 10, .std_ratio = 0.5, .return_removed = true});
         });
  filter("filters.radius_outlier", {{"radius", 0.006}, {"min_neighbors", 5}},
         [](const PointCloud& c) {
           return radius_outlier_removal(c, {.radius = 0.006, .min_neighbors = 5});
         });
  filter(
      "filters.median_depth", {{"window", 3}, {"max_depth_change", 0.05}},
      [](const PointCloud& c) {
        return median_filter_depth(c, {.window = 3, .max_depth_change = 0.05});
      },
      &Inputs::organized);
  filter(
      "filters.bilateral_depth", {{"sigma_spatial", 1.5}, {"sigma_depth", 0.03}},
      [](const PointCloud& c) {
        return bilateral_filter_depth(c, {.sigma_spatial = 1.5, .sigma_depth = 0.03});
      },
      &Inputs::organized);
  // The window starts at (240, 180) of a frame with its principal point at (320, 240).
  filter(
      "filters.fill_holes",
      {{"max_hole_size", 50}, {"fx", 525}, {"fy", 525}, {"cx", 80}, {"cy", 60}},
      [](const PointCloud& c) {
        return fill_depth_holes(
                   c, {.intrinsics = PinholeIntrinsics{c.width, c.height, 525, 525, 80, 60},
                       .max_hole_size = 50})
            .cloud;
      },
      &Inputs::organized);
  filter("filters.transform", {{"matrix", pose}}, [](const PointCloud& c) {
    RigidTransform t = RigidTransform::Identity();
    t.linear() << 0, -1, 0, 1, 0, 0, 0, 0, 1;
    t.translation() << 0.01, 0.1, 0;
    PointCloud out = c;
    transform_in_place(out, t);
    return out;
  });
  filter("filters.delay", {{"seconds", 0}}, [](const PointCloud& c) { return c; });

  auto feature = [&filter](const std::string& name, json given,
                           std::function<void(PointCloud&)> direct,
                           PointCloud Inputs::*input = &Inputs::with_normals) {
    filter(
        name, std::move(given),
        [direct](const PointCloud& c) {
          PointCloud out = c;
          direct(out);
          return out;
        },
        input);
  };
  feature(
      "features.normals", {{"k", 15}, {"orient", "direction"}, {"direction", {0, 0, -1}}},
      [](PointCloud& c) {
        add_normals(c, {.neighborhood = Neighborhood::knn(15),
                        .orient = NormalOrientation::TowardDirection,
                        .direction = {0, 0, -1}});
      },
      &Inputs::cloud);
  feature(
      "features.curvature", {{"k", 12}},
      [](PointCloud& c) {
        const NormalsResult r = estimate_normals(
            c, {.neighborhood = Neighborhood::knn(12), .orient = NormalOrientation::None});
        Attribute& a = c.extra.add("curvature", ScalarType::Float32, 1, c.size());
        std::copy(r.curvature.begin(), r.curvature.end(), a.as<float>().begin());
      },
      &Inputs::cloud);
  feature(
      "features.integral_normals",
      {{"method", "average_3d_gradient"},
       {"smoothing_size", 5},
       {"use_sensor_pose", false},
       {"viewpoint", {0, 0, -1}}},
      [](PointCloud& c) {
        NormalsResult r =
            estimate_integral_normals(c, {.method = IntegralNormalMethod::Average3DGradient,
                                          .smoothing_size = 5,
                                          .viewpoint = Eigen::Vector3f(0, 0, -1)});
        c.normals = std::move(r.normals);
        Attribute& a = c.extra.add("curvature", ScalarType::Float32, 1, c.size());
        std::copy(r.curvature.begin(), r.curvature.end(), a.as<float>().begin());
      },
      &Inputs::organized);
  feature("features.fpfh", {{"k", 0}, {"radius", 0.02}},
          [](PointCloud& c) { add_fpfh(c, {.neighborhood = Neighborhood::within(0.02f)}); });
  feature("features.pfh", {{"k", 10}, {"radius", 0}},
          [](PointCloud& c) { add_pfh(c, {.neighborhood = Neighborhood::knn(10)}); });
  feature("features.boundary", {{"k", 20}, {"angle_threshold", 1.2}}, [](PointCloud& c) {
    add_boundary(c, {.neighborhood = Neighborhood::knn(20), .angle_threshold = 1.2});
  });
  feature("features.principal_curvatures", {{"k", 20}, {"radius", 0.03}}, [](PointCloud& c) {
    add_principal_curvatures(c, {.neighborhood = Neighborhood::hybrid(20, 0.03f)});
  });

  m["filters.merge"] = [](Inputs& in) {
    const std::vector<const PointCloud*> clouds = {&in.cloud, &in.with_normals};
    expect_same(
        run_stage("filters.merge", json::object(), {Data::of(in.cloud), Data::of(in.with_normals)}),
        merge_clouds(clouds).cloud, "filters.merge");
  };
  m["mesh.to_points"] = [](Inputs& in) {
    expect_same(run_stage("mesh.to_points", json::object(), {Data::of(in.mesh)}),
                in.mesh.to_point_cloud(), "mesh.to_points");
  };
  m["synth.range_scan"] = [](Inputs&) {
    const json given = {{"view", 1},    {"views", 4},    {"width", 40},
                        {"height", 30}, {"noise", 0.01}, {"seed", 5}};
    RangeScanOptions o{.width = 40, .height = 30, .noise_sigma = 0.01, .seed = 5};
    o.sensor_to_world = sample_scene_viewpoints(4)[1];
    expect_same(run_stage("synth.range_scan", given, {}), scan_sample_scene(o), "synth.range_scan");
    // In the scanner's frame, with outliers and without normals.
    const json unknown = {{"view", 1},       {"views", 4},       {"width", 40},
                          {"height", 30},    {"outliers", 0.05}, {"frame", "scanner"},
                          {"normals", false}};
    RangeScanOptions u{.width = 40, .height = 30, .outlier_fraction = 0.05};
    u.sensor_to_world = sample_scene_viewpoints(4)[1];
    PointCloud scan = scan_sample_scene(u);
    to_scanner_frame(scan);
    scan.normals.clear();
    expect_same(run_stage("synth.range_scan", unknown, {}), scan, "synth.range_scan scanner");
  };
  m["synth.scene_truth"] = [](Inputs& in) {
    const std::string poses = in.dir.file("true_poses.json");
    const Data got =
        run_stage("synth.scene_truth",
                  {{"views", 2}, {"width", 40}, {"height", 30}, {"poses_out", poses}}, {});
    const std::vector<ScanPose> written = read_pose_json(poses);
    ASSERT_EQ(written.size(), 2u);
    EXPECT_EQ(written[1].scan, "scan 1");
    EXPECT_TRUE(written[1].pose.isApprox(level_scanner_frame(sample_scene_viewpoints(2)[1])));
    // Every vertex lies on a noise-free scan of the scene from those views.
    ASSERT_TRUE(got.mesh);
    PointCloud both;
    for (std::size_t v = 0; v < 2; ++v) {
      RangeScanOptions o{.width = 40, .height = 30, .noise_sigma = 0};
      o.sensor_to_world = sample_scene_viewpoints(2)[v];
      const PointCloud scan = scan_sample_scene(o);
      for (const auto& p : scan.points) {
        if (is_finite(p)) both.points.push_back(p);
      }
    }
    const KdTree tree(both.points);
    std::vector<Neighbor> nb;
    EXPECT_GT(got.mesh->triangles.size(), 1000u);
    for (const auto& p : got.mesh->vertices) {
      tree.knn(p, 1, nb);
      ASSERT_LT(nb[0].squared_distance, 1e-12f);
    }
  };

  // Readers give what the library's readers give; writers write the bytes the library writes.
  for (const char* ext : {"pcd", "ply", "xyz"}) {
    m[std::string("readers.") + ext] = [ext](Inputs& in) {
      const std::string file = in.dir.file(std::string("r.") + ext);
      write_point_cloud(file, in.with_normals);
      expect_same(run_stage(std::string("readers.") + ext, {{"filename", file}}, {}),
                  read_point_cloud(file), file);
    };
  }
  m["readers.auto"] = [](Inputs& in) {
    const std::string file = in.dir.file("auto.ply");
    write_mesh(file, in.mesh);
    const Data got = run_stage("readers.auto", {{"filename", file}}, {});
    ASSERT_TRUE(got.mesh);  // a PLY with faces reads as a mesh
    EXPECT_TRUE(got.mesh->identical_to(read_mesh(file)));
  };
  m["readers.obj"] = [](Inputs& in) {
    const std::string file = in.dir.file("r.obj");
    write_mesh(file, in.mesh);
    const Data got = run_stage("readers.obj", {{"filename", file}, {"as", "point_cloud"}}, {});
    expect_same(got, read_point_cloud(file), file);
  };
  m["readers.gltf"] = [](Inputs& in) {
    const std::string file = in.dir.file("r.glb");
    write_mesh(file, in.mesh);
    const Data got = run_stage("readers.gltf", {{"filename", file}}, {});
    ASSERT_TRUE(got.mesh);
    EXPECT_TRUE(got.mesh->identical_to(read_mesh(file)));
  };
  const std::map<std::string, std::pair<std::string, std::optional<Encoding>>> writers = {
      {"writers.pcd", {"pcd", Encoding::Compressed}},
      {"writers.ply", {"ply", Encoding::BinaryBigEndian}},
      {"writers.xyz", {"xyz", std::nullopt}},
      {"writers.obj", {"obj", std::nullopt}},
      {"writers.gltf", {"glb", std::nullopt}},
      {"writers.auto", {"pcd", Encoding::Ascii}}};
  for (const auto& [name, how] : writers) {
    m[name] = [name, how](Inputs& in) {
      const auto& [ext, encoding] = how;
      const std::string ours = in.dir.file(name + "." + ext);
      const std::string direct = in.dir.file(name + ".direct." + ext);
      json given = {{"filename", ours}};
      if (encoding) given["encoding"] = std::string(encoding_name(*encoding));
      run_stage(name, given, {Data::of(in.with_normals)});
      write_point_cloud(direct, in.with_normals, WriteOptions{encoding});
      EXPECT_EQ(bytes_of(ours), bytes_of(direct)) << name;
    };
  }
  add_registration_checks(m);
  add_surface_checks(m);
  add_hull_checks(m);
  add_segmentation_checks(m);
  add_mesh_checks(m);
  add_rgbd_checks(m);
  return m;
}

TEST(StageRegistry, EveryStageGivesItsLibraryCallsResult) {
  CLOUDFORGE_REQUIRE_DATA(bunny, "clouds/bun0.pcd");
  CLOUDFORGE_REQUIRE_DATA(frame, "rgbd/frame_20121214T142255.814212.pcd");
  CLOUDFORGE_REQUIRE_DATA(cube, "meshes/cube.ply");
  Inputs in;
  in.cloud = read_point_cloud(bunny);
  in.with_normals = in.cloud;
  add_normals(in.with_normals, {.neighborhood = Neighborhood::knn(15)});
  in.organized = window(read_point_cloud(frame), 240, 180, 160, 120);
  in.mesh = read_mesh(cube);
  const auto checks = stage_checks();
  for (const StageDefinition* s : registry().all()) {
    const auto it = checks.find(s->name);
    if (it == checks.end()) {
      ADD_FAILURE() << s->name << " has no check here: add one (stage vs its library call)";
      continue;
    }
    SCOPED_TRACE(s->name);
    it->second(in);
  }
  EXPECT_EQ(checks.size(), registry().all().size()) << "a check names a stage that is gone";
}

}  // namespace
}  // namespace cloudforge
