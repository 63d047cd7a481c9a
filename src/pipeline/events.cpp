// Builders of the run events (names and fields in cloudforge/pipeline/events.hpp).
#include "cloudforge/pipeline/events.hpp"

namespace cloudforge::pipeline::events {

using nlohmann::json;

std::string_view name_of(const json& e) {
  if (!e.is_object()) return {};
  const auto it = e.find(field::kEvent);
  if (it == e.end() || !it->is_string()) return {};
  return it->get_ref<const std::string&>();
}

json pipeline_started(std::string_view pipeline, std::string_view workdir, json stages) {
  return {{field::kEvent, kPipelineStarted},
          {field::kPipeline, pipeline},
          {field::kStages, std::move(stages)},
          {field::kWorkdir, workdir}};
}

json stage_entry(std::string_view tag, std::string_view type, json inputs, json params) {
  return {{field::kTag, tag},
          {field::kType, type},
          {field::kInputs, std::move(inputs)},
          {field::kParams, std::move(params)}};
}

json stage_started(std::string_view stage, std::string_view type) {
  return {{field::kEvent, kStageStarted}, {field::kStage, stage}, {field::kType, type}};
}

json progress(std::string_view stage, double fraction, std::string_view message) {
  return {{field::kEvent, kProgress},
          {field::kStage, stage},
          {field::kFraction, fraction},
          {field::kMessage, message}};
}

json stage_finished(const StageOutcome& o) {
  return {{field::kEvent, kStageFinished},
          {field::kStage, o.stage},
          {field::kType, o.type},
          {field::kStatus, o.status},
          {field::kWallS, o.wall_s},
          {field::kCpuS, o.cpu_s},
          {field::kPeakRssMb, o.peak_rss_mb},
          {field::kSummary, o.summary},
          {field::kPreview, o.preview}};
}

json warning(std::string_view message) {
  return {{field::kEvent, kWarning}, {field::kMessage, message}};
}

json warning(std::string_view stage, std::string_view message) {
  return {{field::kEvent, kWarning}, {field::kStage, stage}, {field::kMessage, message}};
}

json error(std::string_view stage, std::string_view message) {
  return {{field::kEvent, kError}, {field::kStage, stage}, {field::kMessage, message}};
}

json stage_cancelled(std::string_view stage) {
  return {{field::kEvent, kStageCancelled}, {field::kStage, stage}};
}

json pipeline_finished(std::string_view status, double wall_s, std::string_view error) {
  json e = {{field::kEvent, kPipelineFinished}, {field::kStatus, status}, {field::kWallS, wall_s}};
  if (!error.empty()) e[field::kError] = error;
  return e;
}

}  // namespace cloudforge::pipeline::events
