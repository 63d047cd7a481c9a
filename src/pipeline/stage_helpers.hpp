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
