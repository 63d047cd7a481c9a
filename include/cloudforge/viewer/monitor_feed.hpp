#pragma once
// Feeds run events to the monitor: each stage's preview file becomes a viewer layer and the
// event gains its `preview_layer` id. Events come from the executor (run --monitor) or from a
// run folder's events.jsonl (cloudforge monitor RUNDIR), followed while it grows.
#include <atomic>
#include <filesystem>
#include <memory>

#include <nlohmann/json.hpp>

#include "cloudforge/viewer/event_log.hpp"
#include "cloudforge/viewer/layer_store.hpp"

namespace cloudforge::viewer {

class MonitorFeed {
 public:
  // Previews are looked up in run_dir/previews by file name only, so an event log can never point
  // the server at a file outside the run folder.
  MonitorFeed(std::filesystem::path run_dir, std::shared_ptr<LayerStore> layers,
              std::shared_ptr<EventLog> log);
  // Records one event (thread-safe as the executor's sinks require: never called concurrently).
  void record(nlohmann::json event);

 private:
  std::filesystem::path previews_;
  std::shared_ptr<LayerStore> layers_;
  std::shared_ptr<EventLog> log_;
};

// Reads run_dir/events.jsonl into `feed`, then keeps following it (polling every 200 ms) until a
// pipeline_finished event or `stop`. Throws IoError when the file cannot be opened or a complete
// line is not JSON; returns the number of events read.
std::size_t follow_event_file(const std::filesystem::path& run_dir, MonitorFeed& feed,
                              const std::atomic<bool>& stop);

}  // namespace cloudforge::viewer
