// Stages over the core types: merge, rigid transform, synthetic scans, and a delay for demos
// and tests of the live monitor and of --resume.
#include <chrono>
#include <thread>

#include "cloudforge/core/concatenate.hpp"
#include "cloudforge/core/transform.hpp"
#include "cloudforge/pipeline/registry.hpp"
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

}  // namespace

void register_core_stages(StageRegistry& r) {
  r.add(merge_stage());
  r.add(mesh_to_points_stage());
  r.add(transform_stage());
  r.add(delay_stage());
}

}  // namespace cloudforge::pipeline
