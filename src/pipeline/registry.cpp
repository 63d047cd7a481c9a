#include "cloudforge/pipeline/registry.hpp"

#include <algorithm>
#include <filesystem>

#include "cloudforge/core/error.hpp"

namespace cloudforge::pipeline {

std::string port_types_name(PortTypes types) {
  std::string s;
  if (types & kPointCloud) s += "point_cloud";
  if (types & kMesh) s += std::string(s.empty() ? "" : "|") + "mesh";
  return s.empty() ? "none" : s;
}

const ParamSpec* StageDefinition::param(const std::string& n) const {
  for (const ParamSpec& p : params) {
    if (p.name == n) return &p;
  }
  return nullptr;
}

nlohmann::json StageDefinition::to_json() const {
  nlohmann::json ports = nlohmann::json::array();
  for (const PortSpec& p : inputs) {
    ports.push_back(
        {{"name", p.name}, {"types", port_types_name(p.types)}, {"variadic", p.variadic}});
  }
  nlohmann::json ps = nlohmann::json::array();
  for (const ParamSpec& p : params) ps.push_back(p.to_json());
  const char* kinds[] = {"reader", "filter", "writer"};
  return {{"name", name},
          {"description", description},
          {"kind", kinds[static_cast<int>(kind)]},
          {"inputs", ports},
          {"output", port_types_name(output)},
          {"params", ps},
          {"adds_attributes", adds_attributes},
          {"extensions", extensions}};
}

void StageRegistry::add(StageDefinition stage) {
  const std::string name = stage.name;
  if (!stages_.emplace(name, std::move(stage)).second) {
    throw InvalidArgument("stage", "'" + name + "' is registered twice");
  }
}

const StageDefinition* StageRegistry::find(const std::string& name) const {
  auto it = stages_.find(name);
  return it == stages_.end() ? nullptr : &it->second;
}

std::vector<const StageDefinition*> StageRegistry::all() const {
  std::vector<const StageDefinition*> out;
  for (const auto& [name, stage] : stages_) out.push_back(&stage);
  return out;
}

std::string StageRegistry::closest(const std::string& name) const {
  std::vector<std::string> names;
  for (const auto& [n, stage] : stages_) names.push_back(n);
  return nearest_name(name, names);
}

const StageDefinition* StageRegistry::for_extension(const std::string& path, StageKind kind) const {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  for (const auto& [n, stage] : stages_) {
    if (stage.kind != kind) continue;
    if (std::find(stage.extensions.begin(), stage.extensions.end(), ext) !=
        stage.extensions.end()) {
      return &stage;
    }
  }
  return nullptr;
}

const StageRegistry& StageRegistry::builtin() {
  static const StageRegistry registry = [] {
    StageRegistry r;
    register_io_stages(r);
    register_core_stages(r);
    register_filter_stages(r);
    register_feature_stages(r);
    register_registration_stages(r);
    register_surface_stages(r);
    register_hull_stages(r);
    register_segmentation_stages(r);
    register_segmentation_pair_stages(r);
    register_cluster_stages(r);
    register_rgbd_stages(r);
    register_rgbd_fusion_stages(r);
    register_mesh_stages(r);
    register_synth_stages(r);
    return r;
  }();
  return registry;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t substitute = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, substitute});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string nearest_name(const std::string& name, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(2, name.size() / 3) + 1;
  for (const std::string& c : candidates) {
    // An abbreviation ("secs" for "seconds") is as good as a one-letter typo.
    const bool abbreviation = name.size() >= 3 && c.size() > name.size() &&
                              c.compare(0, 2, name, 0, 2) == 0 &&
                              edit_distance(name, c) == c.size() - name.size();
    const std::size_t d = abbreviation ? 1 : edit_distance(name, c);
    if (d < best_distance) best_distance = d, best = c;
  }
  return best;
}

}  // namespace cloudforge::pipeline
