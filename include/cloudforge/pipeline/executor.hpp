#pragma once
// Runs a validated pipeline: independent branches concurrently, progress and timings per stage,
// run events as JSON objects, an optional run directory with previews, kept intermediates and
// --resume from content hashes.
#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cloudforge/pipeline/pipeline.hpp"

namespace cloudforge::pipeline {

// Receives every run event (names and fields: cloudforge/pipeline/events.hpp; schema:
// web/schema/run_events.schema.json). Called from several threads, never concurrently.
using EventSink = std::function<void(const nlohmann::json& event)>;

struct RunOptions {
  std::filesystem::path workdir;        // run directory; empty: none (no previews, no resume)
  bool keep_intermediate = false;       // keep every stage's output in workdir/intermediate
  bool resume = false;                  // reuse outputs of unchanged stages from workdir (file
                                        // readers are re-read, not saved)
  std::size_t jobs = 2;                 // stages allowed to run at the same time (>= 1)
  std::size_t preview_points = 200000;  // points in each stage's preview file (0: no previews)
  const std::atomic<bool>* cancel = nullptr;  // raise to stop cleanly (Ctrl-C)
  std::vector<EventSink> sinks;
};

enum class StageStatus { Pending, Running, Done, Cached, Failed, Cancelled, NotRun };
const char* stage_status_name(StageStatus s);

struct StageReport {
  std::string tag, type;
  StageStatus status = StageStatus::Pending;
  double wall_seconds = 0;
  double cpu_seconds = 0;  // process CPU time while the stage ran (exact when it ran alone)
  double peak_rss_mb = 0;  // process peak resident memory when the stage finished
  nlohmann::json summary;  // points, bbox, attributes, ...
  std::string preview;     // path of the preview file, if any
  std::string error;
};

struct RunReport {
  bool ok = false;
  bool cancelled = false;
  double wall_seconds = 0;
  std::string error;                // first failure
  std::vector<StageReport> stages;  // in pipeline declaration order
};

// Runs `pipeline`; never throws for a stage failure (it is reported in RunReport and as an
// event) but throws IoError when the run directory cannot be created.
RunReport run_pipeline(const Pipeline& pipeline, const RunOptions& options = {});

// The summary the executor reports for an output (points, finite, bbox, organized size,
// attributes; for meshes vertices and triangles).
nlohmann::json summarize_data(const Data& data);

}  // namespace cloudforge::pipeline
