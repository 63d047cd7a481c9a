#pragma once
// Private to pipeline/: the builders every stage family uses to turn a StageParams declaration
// and a library call into a StageDefinition.
#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "cloudforge/pipeline/registry.hpp"
#include "cloudforge/pipeline/stage_params.hpp"

namespace cloudforge::pipeline::detail {

template <class Options>
using OptionsCheck = std::function<std::vector<ParamProblem>(const Options&)>;

// A stage whose parameters are `params`; `run(inputs, options, context)` gets the filled options.
template <class Options, class Run>
StageDefinition bound_stage(std::string name, std::string description, StageParams<Options> params,
                            Run run, std::type_identity_t<OptionsCheck<Options>> check = {}) {
  auto shared = std::make_shared<const StageParams<Options>>(std::move(params));
  StageDefinition s;
  s.name = std::move(name);
  s.description = std::move(description);
  s.params.assign(shared->specs().begin(), shared->specs().end());
  s.bound_fields = [shared](const nlohmann::json& values) {
    return shared->read_back(shared->fill(values));
  };
  s.run = [shared, run = std::move(run)](const std::vector<Data>& in, const ParamValues& p,
                                         StageContext& ctx) {
    return run(in, shared->fill(p.json()), ctx);
  };
  if (check) {
    s.check = [shared, check = std::move(check)](const ParamValues& p) {
      return check(shared->fill(p.json()));
    };
  }
  return s;
}

// A stage from one point cloud to another: `filter(cloud, options, context)`.
template <class Options, class Filter>
StageDefinition cloud_filter(std::string name, std::string description, StageParams<Options> params,
                             Filter filter,
                             std::type_identity_t<OptionsCheck<Options>> check = {}) {
  StageDefinition s = bound_stage(
      std::move(name), std::move(description), std::move(params),
      [filter = std::move(filter)](const std::vector<Data>& in, const Options& o,
                                   StageContext& ctx) {
        return Data::of(filter(*in.at(0).cloud, o, ctx));
      },
      std::move(check));
  s.inputs = {{"in", kPointCloud, false}};
  return s;
}

// A stage from a point cloud to a mesh (surface reconstruction): `build(cloud, options, context)`.
template <class Options, class Build>
StageDefinition cloud_to_mesh(std::string name, std::string description,
                              StageParams<Options> params, Build build,
                              std::type_identity_t<OptionsCheck<Options>> check = {}) {
  StageDefinition s = bound_stage(
      std::move(name), std::move(description), std::move(params),
      [build = std::move(build)](const std::vector<Data>& in, const Options& o, StageContext& ctx) {
        return Data::of(build(*in.at(0).cloud, o, ctx));
      },
      std::move(check));
  s.inputs = {{"in", kPointCloud, false}};
  s.output = kMesh;
  return s;
}

// A stage from one mesh to another (mesh processing): `process(mesh, options, context)`.
template <class Options, class Process>
StageDefinition mesh_filter(std::string name, std::string description, StageParams<Options> params,
                            Process process,
                            std::type_identity_t<OptionsCheck<Options>> check = {}) {
  StageDefinition s = bound_stage(
      std::move(name), std::move(description), std::move(params),
      [process = std::move(process)](const std::vector<Data>& in, const Options& o,
                                     StageContext& ctx) {
        return Data::of(process(*in.at(0).mesh, o, ctx));
      },
      std::move(check));
  s.inputs = {{"in", kMesh, false}};
  s.output = kMesh;
  return s;
}

// A stage that adds per-point fields (`adds`) to a copy of its input cloud:
// `feature(cloud, options, context)` stores them (an add_* library call).
template <class Options, class Feature>
StageDefinition cloud_feature(std::string name, std::string description,
                              StageParams<Options> params, std::vector<std::string> adds,
                              Feature feature,
                              std::type_identity_t<OptionsCheck<Options>> check = {}) {
  StageDefinition s = cloud_filter(
      std::move(name), std::move(description), std::move(params),
      [feature = std::move(feature)](const PointCloud& in, const Options& o, StageContext& ctx) {
        PointCloud out = in;
        feature(out, o, ctx);
        return out;
      },
      std::move(check));
  s.adds_attributes = std::move(adds);
  return s;
}

// `s` (a cloud_feature) also taking a mesh: it runs on the vertices and the mesh keeps its faces,
// gaining the vertex arrays the feature adds (normals, extra fields).
inline StageDefinition on_mesh_vertices_too(StageDefinition s) {
  s.inputs.at(0).types = kPointCloud | kMesh;
  s.output = kPointCloud | kMesh;  // the input's type
  s.run = [cloud_run = std::move(s.run)](const std::vector<Data>& in, const ParamValues& p,
                                         StageContext& ctx) {
    if (!in.at(0).mesh) return cloud_run(in, p, ctx);
    const Data vertices = cloud_run({Data::of(in[0].mesh->to_point_cloud())}, p, ctx);
    TriangleMesh mesh = *in[0].mesh;
    mesh.vertex_normals = vertices.cloud->normals;
    mesh.vertex_colors = vertices.cloud->colors;
    mesh.vertex_extra = vertices.cloud->extra;
    return Data::of(std::move(mesh));
  };
  return s;
}

// Reports `ctx.warn(message)` when the stage has a place to say it.
inline void warn(StageContext& ctx, const std::string& message) {
  if (ctx.warn) ctx.warn(message);
}

}  // namespace cloudforge::pipeline::detail
