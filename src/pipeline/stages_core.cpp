// Stages over the core types: merge, rigid transform, synthetic scans, and a delay for demos
// and tests of the live monitor and of --resume.
#include <chrono>
#include <thread>

#include "cloudforge/core/concatenate.hpp"
#include "cloudforge/core/transform.hpp"
#include "cloudforge/pipeline/registry.hpp"
#include "cloudforge/synth/range_scanner.hpp"
#include "pipeline/stage_helpers.hpp"

namespace cloudforge::pipeline {
namespace {

StageDefinition merge_stage() {
  StageDefinition s;
  s.name = "filters.merge";
  s.description =
      "Concatenate point clouds, or meshes (every array any input has is kept, filled where "
      "missing)";
  s.inputs = {{"in", kPointCloud | kMesh, true}};
  s.output = kPointCloud | kMesh;  // the inputs' type (validation refuses a mix)
  s.run = [](const std::vector<Data>& in, const ParamValues&, StageContext& ctx) {
    std::vector<std::string> notes;
    Data out;
    if (in.at(0).mesh) {
      std::vector<const TriangleMesh*> meshes;
      for (const Data& d : in) meshes.push_back(d.mesh.get());
      MeshMergeResult r = merge_meshes(meshes);
      notes = std::move(r.notes);
      out = Data::of(std::move(r.mesh));
    } else {
      std::vector<const PointCloud*> clouds;
      for (const Data& d : in) clouds.push_back(d.cloud.get());
      MergeResult r = merge_clouds(clouds);
      notes = std::move(r.notes);
      out = Data::of(std::move(r.cloud));
    }
    for (const std::string& n : notes) {
      if (ctx.warn) ctx.warn(n);
    }
    return out;
  };
  return s;
}

StageDefinition mesh_to_points_stage() {
  StageDefinition s;
  s.name = "mesh.to_points";
  s.description =
      "A mesh's vertices (with their normals, colours, fields) as a point cloud: drops the faces";
  s.inputs = {{"in", kMesh, false}};
  s.output = kPointCloud;
  s.run = [](const std::vector<Data>& in, const ParamValues&, StageContext&) {
    return Data::of(in.at(0).mesh->to_point_cloud());
  };
  return s;
}

struct TransformOptions {
  RigidTransform matrix = RigidTransform::Identity();
};

StageDefinition transform_stage() {
  StageParams<TransformOptions> p;
  p.add("matrix", &TransformOptions::matrix, "",
        "Row-major 4x4 rigid transform (rotation must be orthonormal)");
  StageDefinition s = detail::bound_stage(
      "filters.transform", "Apply a rigid transform (row-major 4x4) to a cloud or mesh", p,
      [](const std::vector<Data>& in, const TransformOptions& o, StageContext&) {
        if (in.at(0).mesh) {
          TriangleMesh mesh = *in[0].mesh;
          transform_in_place(mesh, o.matrix);
          return Data::of(std::move(mesh));
        }
        PointCloud cloud = *in[0].cloud;
        transform_in_place(cloud, o.matrix);
        return Data::of(std::move(cloud));
      });
  s.inputs = {{"in", kPointCloud | kMesh, false}};
  s.output = kPointCloud | kMesh;  // the input's type
  return s;
}

struct DelayOptions {
  double seconds = 1.0;
};

StageDefinition delay_stage() {
  StageParams<DelayOptions> p;
  p.add("seconds", &DelayOptions::seconds, "s", "How long to wait").in(0, 3600);
  StageDefinition s = detail::bound_stage(
      "filters.delay",
      "Pass the input through unchanged after a delay (demos, monitor and resume tests)", p,
      [](const std::vector<Data>& in, const DelayOptions& o, StageContext& ctx) {
        const auto total = std::chrono::duration<double>(o.seconds);
        const auto start = std::chrono::steady_clock::now();
        for (;;) {
          ctx.progress.check_cancelled();
          const auto elapsed = std::chrono::steady_clock::now() - start;
          if (elapsed >= total) break;
          ctx.progress.update(std::chrono::duration<double>(elapsed) / total, "waiting");
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        return in.at(0);
      });
  s.inputs = {{"in", kPointCloud | kMesh, false}};
  s.output = kPointCloud | kMesh;
  return s;
}

// The scanner's options plus which of `views` viewpoints around the scene it stands at.
struct RangeScanStageOptions : RangeScanOptions {
  std::size_t view = 0;
  std::size_t views = 3;
};

StageDefinition range_scan_stage() {
  using Scan = RangeScanStageOptions;
  StageParams<Scan> p;
  p.add("view", &Scan::view, "", "Which of `views` viewpoints around the scene").in(0, 359);
  p.add("views", &Scan::views, "", "Number of viewpoints the scene is seen from").in(1, 360);
  p.add("width", &Scan::width, "px", "Scan width").in(1, 20000);
  p.add("height", &Scan::height, "px", "Scan height").in(1, 20000);
  p.add("fov", &Scan::horizontal_fov_deg, "deg", "Horizontal field of view").in(1, 179);
  p.add("noise", &Scan::noise_sigma, "m", "Range noise sigma").in(0, 1);
  p.add("seed", &Scan::seed, "", "Noise seed");
  StageDefinition s = detail::bound_stage(
      "synth.range_scan",
      "Ray-cast the built-in sample scene into an organized noisy scan with a known pose", p,
      [](const std::vector<Data>&, Scan o, StageContext&) {
        o.sensor_to_world = sample_scene_viewpoints(o.views)[o.view];
        return Data::of(scan_sample_scene(o));
      },
      detail::OptionsCheck<Scan>([](const Scan& o) {
        std::vector<ParamProblem> out;
        if (o.view >= o.views) {
          out.push_back(
              {"view", "view must be < views (" + std::to_string(o.views) + ")", {"views"}});
        }
        return out;
      }));
  s.kind = StageKind::Reader;
  s.adds_attributes = {"normals", "colors", "intensity", "object"};
  s.output_for = [](const ParamValues&) { return PortTypes{kPointCloud}; };
  return s;
}

}  // namespace

void register_core_stages(StageRegistry& r) {
  r.add(merge_stage());
  r.add(mesh_to_points_stage());
  r.add(transform_stage());
  r.add(delay_stage());
  r.add(range_scan_stage());
}

}  // namespace cloudforge::pipeline
