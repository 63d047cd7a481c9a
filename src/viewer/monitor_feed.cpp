// Run events into the monitor's log, previews into the layer store.
#include "cloudforge/viewer/monitor_feed.hpp"

#include <chrono>
#include <fstream>
#include <thread>

#include "cloudforge/core/error.hpp"
#include "cloudforge/pipeline/events.hpp"
#include "cloudforge/viewer/path_safety.hpp"

namespace cloudforge::viewer {

namespace fs = std::filesystem;
namespace events = pipeline::events;

MonitorFeed::MonitorFeed(fs::path run_dir, std::shared_ptr<LayerStore> layers,
                         std::shared_ptr<EventLog> log)
    : previews_(std::move(run_dir) / "previews"),
      layers_(std::move(layers)),
      log_(std::move(log)) {}

void MonitorFeed::record(nlohmann::json event) {
  const auto preview = event.find(events::field::kPreview);
  if (preview != event.end() && preview->is_string() && !preview->get<std::string>().empty()) {
    // By file name only, and never through a symlink that leaves previews/.
    const std::string name = fs::path(preview->get<std::string>()).filename().string();
    const auto file = resolve_under_root(previews_, name);
    std::error_code ec;
    if (file && fs::is_regular_file(*file, ec)) {
      event[events::field::kPreviewLayer] =
          layers_->add(*file, event.value(events::field::kStage, name));
    }
  }
  log_->append(event);
  if (events::is(event, events::kPipelineFinished)) log_->close();
}

std::size_t follow_event_file(const fs::path& run_dir, MonitorFeed& feed,
                              const std::atomic<bool>& stop) {
  const fs::path path = run_dir / "events.jsonl";
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path.string(), "cannot open the run's event log");
  std::size_t count = 0, line_number = 0;
  std::string pending;
  while (!stop) {
    std::string chunk;
    if (std::getline(in, chunk)) {
      pending += chunk;
      if (in.eof()) {  // a line still being written: wait for its newline
        in.clear();
        continue;
      }
      ++line_number;
      if (pending.empty()) continue;
      nlohmann::json event;
      try {
        event = nlohmann::json::parse(pending);
      } catch (const nlohmann::json::exception&) {
        throw IoError(path.string(), PositionKind::Line, line_number, "not a JSON event");
      }
      pending.clear();
      ++count;
      const bool finished = events::is(event, events::kPipelineFinished);
      feed.record(std::move(event));
      if (finished) return count;
    } else {
      in.clear();
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  }
  return count;
}

}  // namespace cloudforge::viewer
