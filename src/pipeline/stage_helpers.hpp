#pragma once
// Private to pipeline/: the builders and parameter readers the filter and feature stages share.
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/pipeline/registry.hpp"

namespace cloudforge::pipeline::stage_helpers {

using CloudFilter = std::function<PointCloud(const PointCloud&, const ParamValues&, StageContext&)>;
using CloudFeature = std::function<void(PointCloud&, const ParamValues&, StageContext&)>;

// A stage from one point cloud to another.
inline StageDefinition cloud_filter(std::string name, std::string description,
                                    std::vector<ParamSpec> params, CloudFilter filter) {
  StageDefinition s;
  s.name = std::move(name);
  s.description = std::move(description);
  s.inputs = {{"in", kPointCloud, false}};
  s.params = std::move(params);
  s.run = [filter = std::move(filter)](const std::vector<Data>& in, const ParamValues& p,
                                       StageContext& ctx) {
    return Data::of(filter(*in.at(0).cloud, p, ctx));
  };
  return s;
}

// A stage that adds per-point fields (`adds`) to a copy of its input cloud.
inline StageDefinition cloud_feature(std::string name, std::string description,
                                     std::vector<ParamSpec> params, std::vector<std::string> adds,
                                     CloudFeature feature) {
  StageDefinition s =
      cloud_filter(std::move(name), std::move(description), std::move(params),
                   [feature = std::move(feature)](const PointCloud& in, const ParamValues& p,
                                                  StageContext& ctx) {
                     PointCloud out = in;
                     feature(out, p, ctx);
                     return out;
                   });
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

inline ParamSpec positive(ParamSpec p) {
  return with_range(std::move(p), 0, true, std::nullopt, false);
}
inline ParamSpec at_least(ParamSpec p, double min) {
  return with_range(std::move(p), min, false, std::nullopt, false);
}

inline std::size_t count(const ParamValues& p, const std::string& name) {
  return static_cast<std::size_t>(p.integer(name));
}

inline Eigen::Vector3f vec3(const ParamValues& p, const std::string& name) {
  const auto v = p.numbers(name);
  return {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
}

// A points3 parameter (nested [[x, y, z], ...] or flat) as points.
inline std::vector<Eigen::Vector3f> points3(const ParamValues& p, const std::string& name) {
  std::vector<double> flat;
  for (const auto& e : p.json().at(name)) {
    if (e.is_array()) {
      for (const auto& c : e) flat.push_back(c.get<double>());
    } else {
      flat.push_back(e.get<double>());
    }
  }
  std::vector<Eigen::Vector3f> out;
  for (std::size_t i = 0; i + 2 < flat.size(); i += 3) {
    out.emplace_back(static_cast<float>(flat[i]), static_cast<float>(flat[i + 1]),
                     static_cast<float>(flat[i + 2]));
  }
  return out;
}

}  // namespace cloudforge::pipeline::stage_helpers
