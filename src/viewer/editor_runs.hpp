#pragma once
// Pipelines run by the editor inside the server process, one at a time, each in a run folder
// under WORKSPACE/.cloudforge/runs/ID whose events feed the monitor (internal to viewer/).
#include <atomic>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "cloudforge/pipeline/pipeline.hpp"
#include "cloudforge/viewer/event_log.hpp"
#include "cloudforge/viewer/layer_store.hpp"

namespace cloudforge::viewer::detail {

class EditorRuns {
 public:
  EditorRuns(std::filesystem::path root, std::shared_ptr<LayerStore> layers);
  ~EditorRuns();  // cancels a run in progress and waits for it
  EditorRuns(const EditorRuns&) = delete;
  EditorRuns& operator=(const EditorRuns&) = delete;

  // A new run folder's path and id (WORKSPACE/.cloudforge/runs/ID, created), or nullopt while a
  // run is in progress.
  std::optional<std::pair<std::string, std::filesystem::path>> reserve();
  // Starts `p` (already checked, with its event log at folder/events.jsonl) on the reserved
  // folder in a background thread; `source` is the pipeline's workspace path.
  void start(pipeline::Pipeline p, const std::string& id, const std::string& source);
  // Gives a reservation back when the pipeline was refused.
  void release(const std::string& id);
  // Finished and running runs, newest first: [{id, pipeline, status, wall_s}].
  nlohmann::json list() const;
  // The events of run `id` ("" = the latest run): live for the current run, else read back from
  // its folder; nullptr when there is no such run.
  std::shared_ptr<EventLog> events(const std::string& id);
  std::filesystem::path runs_dir() const { return runs_; }

 private:
  // cache_: every run's stage results and previews, so pressing run again after a change
  // recomputes only the stages after it (runs_/ID keeps each run's events and summary).
  std::filesystem::path root_, runs_, cache_;
  std::shared_ptr<LayerStore> layers_;
  mutable std::mutex mutex_;
  std::string current_;  // reserved or running; "" when idle
  std::string latest_;
  std::map<std::string, std::shared_ptr<EventLog>> logs_;  // read or live, by id
  std::atomic<bool> cancel_{false};
  std::thread worker_;
};

// True for a run id as reserve() makes them (digits, letters and '-').
bool is_run_id(const std::string& id);

}  // namespace cloudforge::viewer::detail
