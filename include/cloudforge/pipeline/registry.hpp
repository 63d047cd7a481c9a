#pragma once
// The registry of every stage cloudforge offers.
#include <map>
#include <string>
#include <vector>

#include "cloudforge/pipeline/stage.hpp"

namespace cloudforge::pipeline {

class StageRegistry {
 public:
  // The registry holding every built-in stage (built on first use).
  static const StageRegistry& builtin();

  void add(StageDefinition stage);  // throws InvalidArgument on a duplicate name
  const StageDefinition* find(const std::string& name) const;
  std::vector<const StageDefinition*> all() const;  // sorted by name
  // The registered name nearest to `name` by edit distance, or empty when none is close.
  std::string closest(const std::string& name) const;
  // The reader (or writer) a bare filename with this extension maps to, or nullptr.
  const StageDefinition* for_extension(const std::string& path, StageKind kind) const;

 private:
  std::map<std::string, StageDefinition> stages_;
};

// Registration functions of each stage family (called by builtin()).
void register_io_stages(StageRegistry& registry);
void register_core_stages(StageRegistry& registry);
void register_filter_stages(StageRegistry& registry);
void register_feature_stages(StageRegistry& registry);
void register_registration_stages(StageRegistry& registry);
void register_surface_stages(StageRegistry& registry);
void register_hull_stages(StageRegistry& registry);
void register_segmentation_stages(StageRegistry& registry);
void register_segmentation_pair_stages(StageRegistry& registry);
void register_cluster_stages(StageRegistry& registry);
void register_rgbd_stages(StageRegistry& registry);
void register_rgbd_fusion_stages(StageRegistry& registry);
void register_mesh_stages(StageRegistry& registry);
void register_synth_stages(StageRegistry& registry);

// Edit distance used for "did you mean" suggestions.
std::size_t edit_distance(const std::string& a, const std::string& b);
// The candidate nearest to `name` within a distance of max(2, name.size() / 3), or empty.
std::string nearest_name(const std::string& name, const std::vector<std::string>& candidates);

}  // namespace cloudforge::pipeline
