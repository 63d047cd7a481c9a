// The names and summaries a run reports.
#include "cloudforge/pipeline/executor.hpp"
#include "cloudforge/stats/cloud_summary.hpp"

namespace cloudforge::pipeline {
namespace {

using nlohmann::json;

json bbox_json(const CloudSummary& s) {
  return {{"min", {s.min.x(), s.min.y(), s.min.z()}}, {"max", {s.max.x(), s.max.y(), s.max.z()}}};
}

}  // namespace

const char* stage_status_name(StageStatus s) {
  switch (s) {
    case StageStatus::Pending:
      return "pending";
    case StageStatus::Running:
      return "running";
    case StageStatus::Done:
      return "done";
    case StageStatus::Cached:
      return "cached";
    case StageStatus::Failed:
      return "failed";
    case StageStatus::Cancelled:
      return "cancelled";
    case StageStatus::NotRun:
      return "not_run";
  }
  return "?";
}

json summarize_data(const Data& data) {
  if (data.mesh) {
    const CloudSummary s =
        summarize(std::span<const Eigen::Vector3f>(data.mesh->vertices), {.spacing_samples = 0});
    json j = {{"type", "mesh"},
              {"vertices", data.mesh->vertices.size()},
              {"triangles", data.mesh->triangles.size()}};
    if (s.finite > 0) j["bbox"] = bbox_json(s);
    return j;
  }
  const PointCloud& c = *data.cloud;
  const CloudSummary s = summarize(c, {.spacing_samples = 0});
  json attributes = json::array();
  if (c.has_normals()) attributes.push_back("normals");
  if (c.has_colors()) attributes.push_back("colors");
  if (c.has_intensity()) attributes.push_back("intensity");
  for (const auto& e : c.extra) attributes.push_back(e.name);
  json j = {{"type", "point_cloud"},
            {"points", s.points},
            {"finite", s.finite},
            {"attributes", attributes}};
  if (c.is_organized()) j["organized"] = {c.width, c.height};
  if (s.finite > 0) j["bbox"] = bbox_json(s);
  return j;
}

}  // namespace cloudforge::pipeline
