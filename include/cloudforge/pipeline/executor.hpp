#pragma once
// Runs a validated pipeline: independent branches concurrently, progress and timings per stage,
// run events as JSON objects, an optional run directory with previews and a cache of stage
// results under content keys, so that a run again in the same folder runs only what changed.
#include <atomic>
#include <cstdint>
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
  std::filesystem::path workdir;  // run directory; empty: none (no previews, no cache)
  // With a workdir: reuse the results of stages whose key (tool build, type, parameters, inputs'
  // keys, a reader's file content) is unchanged; false recomputes every stage (results are still
  // saved). File readers read their file again rather than keep a copy.
  bool reuse = true;
  // Bytes of results (and previews) kept in workdir after the run, least recently used removed
  // first; the current pipeline's results are always kept.
  std::uint64_t cache_budget_bytes = std::uint64_t{2} << 30;
  bool keep_intermediate = false;       // keep every result: no budget
  std::string tool_id;                  // part of every key; empty: tool_build_id()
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

// The run folder's cache after a run.
struct CacheReport {
  std::size_t reused = 0;   // stages reported cached
  std::size_t ran = 0;      // stages that ran
  std::uint64_t bytes = 0;  // kept in the run folder
  std::size_t results = 0;  // stage results kept
  std::size_t evicted = 0;  // results of earlier runs removed to fit the budget
};

struct RunReport {
  bool ok = false;
  bool cancelled = false;
  double wall_seconds = 0;
  std::string error;                // first failure
  std::vector<StageReport> stages;  // in pipeline declaration order
  CacheReport cache;                // counts only; bytes and results zero without a workdir
};

// Runs `pipeline`; never throws for a stage failure (it is reported in RunReport and as an
// event) but throws IoError when the run directory cannot be created.
RunReport run_pipeline(const Pipeline& pipeline, const RunOptions& options = {});

// "cloudforge VERSION build ID" (the linker's build id): results of another build are not reused.
const std::string& tool_build_id();

// The summary the executor reports for an output (points, finite, bbox, organized size,
// attributes; for meshes vertices and triangles).
nlohmann::json summarize_data(const Data& data);

}  // namespace cloudforge::pipeline
