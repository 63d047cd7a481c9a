#pragma once
// The run events: the only place in C++ that spells an event's name or field. The executor emits
// them (through RunOptions::sinks, --events FILE, DIR/events.jsonl), the monitor forwards them to
// the browser, the CLI draws its progress from them. web/schema/run_events.schema.json describes
// the same events for the web front end and the tests (tests/pipeline/test_run_events.cpp checks
// that the names here and there agree and that a real run's events match the schema).
#include <array>
#include <string_view>

#include <nlohmann/json.hpp>

namespace cloudforge::pipeline::events {

// Event names: the value of every event's `event` field.
inline constexpr char kPipelineStarted[] = "pipeline_started";
inline constexpr char kStageStarted[] = "stage_started";
inline constexpr char kProgress[] = "progress";
inline constexpr char kStageFinished[] = "stage_finished";
inline constexpr char kWarning[] = "warning";
inline constexpr char kError[] = "error";  // a stage failed
inline constexpr char kStageCancelled[] = "stage_cancelled";
inline constexpr char kPipelineFinished[] = "pipeline_finished";

// Every event name above, in the order a run can emit them.
inline constexpr std::array<std::string_view, 8> kAllEvents = {
    kPipelineStarted, kStageStarted, kProgress,       kStageFinished,
    kWarning,         kError,        kStageCancelled, kPipelineFinished};

// Field names.
namespace field {
inline constexpr char kEvent[] = "event";  // every event: its name
inline constexpr char kTime[] = "time";    // every event: seconds since the run started
inline constexpr char kPipeline[] = "pipeline";
inline constexpr char kWorkdir[] = "workdir";
inline constexpr char kStages[] = "stages";  // pipeline_started: [{tag, type, inputs, params}]
inline constexpr char kTag[] = "tag";
inline constexpr char kType[] = "type";
inline constexpr char kInputs[] = "inputs";
inline constexpr char kParams[] = "params";
inline constexpr char kStage[] = "stage";  // the tag of the stage an event is about
inline constexpr char kFraction[] = "fraction";
inline constexpr char kMessage[] = "message";
inline constexpr char kStatus[] = "status";
inline constexpr char kWallS[] = "wall_s";
inline constexpr char kCpuS[] = "cpu_s";
inline constexpr char kPeakRssMb[] = "peak_rss_mb";
inline constexpr char kSummary[] = "summary";
inline constexpr char kPreview[] = "preview";
inline constexpr char kError[] = "error";  // pipeline_finished: the first failure
// Added by the monitor (viewer::MonitorFeed) when a stage's preview became a viewer layer.
inline constexpr char kPreviewLayer[] = "preview_layer";
}  // namespace field

// pipeline_finished's status (a stage_finished status is stage_status_name(): done or cached).
namespace run_status {
inline constexpr char kOk[] = "ok";
inline constexpr char kFailed[] = "failed";
inline constexpr char kCancelled[] = "cancelled";
}  // namespace run_status

// The event's name, or "" when `e` is not an object with a string `event`.
std::string_view name_of(const nlohmann::json& e);
// True when `e` is the event `name`.
inline bool is(const nlohmann::json& e, std::string_view name) {
  return name_of(e) == name;
}

// Builders: each returns the event with every field the schema requires except `time`, which
// the executor adds when it emits it.
nlohmann::json pipeline_started(std::string_view pipeline, std::string_view workdir,
                                nlohmann::json stages);
// One entry of pipeline_started's `stages`.
nlohmann::json stage_entry(std::string_view tag, std::string_view type, nlohmann::json inputs,
                           nlohmann::json params);
nlohmann::json stage_started(std::string_view stage, std::string_view type);
nlohmann::json progress(std::string_view stage, double fraction, std::string_view message);
struct StageOutcome {
  std::string_view stage, type, status;
  double wall_s = 0, cpu_s = 0, peak_rss_mb = 0;
  nlohmann::json summary;
  std::string_view preview;
};
nlohmann::json stage_finished(const StageOutcome& outcome);
// A warning about the whole pipeline (no `stage`) or about one stage.
nlohmann::json warning(std::string_view message);
nlohmann::json warning(std::string_view stage, std::string_view message);
nlohmann::json error(std::string_view stage, std::string_view message);
nlohmann::json stage_cancelled(std::string_view stage);
// `error` empty: the event has no `error` field.
nlohmann::json pipeline_finished(std::string_view status, double wall_s, std::string_view error);

}  // namespace cloudforge::pipeline::events
