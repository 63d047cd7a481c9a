// The editor's runs: one background thread at a time, events into the monitor's log.
#include "editor_runs.hpp"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <fstream>

#include "cloudforge/core/error.hpp"
#include "cloudforge/pipeline/events.hpp"
#include "cloudforge/pipeline/executor.hpp"
#include "cloudforge/viewer/monitor_feed.hpp"

namespace cloudforge::viewer::detail {

namespace fs = std::filesystem;
using nlohmann::json;
namespace events = pipeline::events;

namespace {

// run.json through a rename, so /api/runs never reads it half written.
void write_summary(const fs::path& dir, const json& summary) {
  const fs::path temp = dir / "run.json.tmp";
  std::ofstream(temp, std::ios::trunc) << summary.dump() << '\n';
  std::error_code ec;
  fs::rename(temp, dir / "run.json", ec);
}

// A message as the page shows it: file names relative to the workspace.
std::string relative_to(std::string message, const fs::path& root) {
  const std::string prefix = root.string() + "/";
  for (std::size_t at; (at = message.find(prefix)) != std::string::npos;) {
    message.erase(at, prefix.size());
  }
  return message;
}

}  // namespace

bool is_run_id(const std::string& id) {
  return !id.empty() && id.size() <= 64 && std::all_of(id.begin(), id.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-';
  });
}

EditorRuns::EditorRuns(fs::path root, std::shared_ptr<LayerStore> layers)
    : root_(std::move(root)),
      runs_(root_ / ".cloudforge" / "runs"),
      cache_(root_ / ".cloudforge" / "cache"),
      layers_(std::move(layers)) {}

EditorRuns::~EditorRuns() {
  cancel_ = true;
  if (worker_.joinable()) worker_.join();
}

std::optional<std::pair<std::string, fs::path>> EditorRuns::reserve() {
  std::lock_guard lock(mutex_);
  if (!current_.empty()) return std::nullopt;
  fs::create_directories(runs_);
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &utc);
  for (int n = 1;; ++n) {
    char id[48];
    std::snprintf(id, sizeof id, "%s-%03d", stamp, n);
    if (fs::create_directory(runs_ / id)) {
      current_ = id;
      return std::make_pair(std::string(id), runs_ / id);
    }
  }
}

void EditorRuns::release(const std::string& id) {
  std::lock_guard lock(mutex_);
  if (current_ == id) current_.clear();
  std::error_code ec;
  fs::remove_all(runs_ / id, ec);
}

void EditorRuns::start(pipeline::Pipeline p, const std::string& id, const std::string& source) {
  std::lock_guard lock(mutex_);
  if (worker_.joinable()) worker_.join();  // the previous run has finished: current_ was free
  const fs::path dir = runs_ / id;
  auto log = std::make_shared<EventLog>();
  auto feed = std::make_shared<MonitorFeed>(cache_, layers_, log);
  logs_[id] = log;
  latest_ = id;
  cancel_ = false;
  write_summary(dir, {{"id", id}, {"pipeline", source}, {"status", "running"}});
  worker_ = std::thread([this, p = std::move(p), id, dir, source, log, feed] {
    std::ofstream file(dir / "events.jsonl", std::ios::trunc);
    pipeline::RunOptions options;
    options.workdir = cache_;
    options.cancel = &cancel_;
    options.sinks.push_back([&file](const json& e) { file << e.dump() << '\n' << std::flush; });
    options.sinks.push_back([feed](const json& e) { feed->record(e); });
    json summary = {{"id", id}, {"pipeline", source}};
    try {
      const pipeline::RunReport report = pipeline::run_pipeline(p, options);
      summary["status"] = report.ok ? "ok" : report.cancelled ? "cancelled" : "failed";
      summary["wall_s"] = report.wall_seconds;
      summary["error"] = relative_to(report.error, root_);
    } catch (const std::exception& e) {
      // No stage ran: the page still needs the end of the run.
      summary["status"] = "failed";
      summary["error"] = relative_to(e.what(), root_);
      log->append({{events::field::kEvent, events::kPipelineFinished},
                   {events::field::kStatus, "failed"},
                   {events::field::kWallS, 0.0},
                   {events::field::kError, relative_to(e.what(), root_)}});
      log->close();
    }
    // Under the lock: whoever reads the final run.json can start the next run at once.
    std::lock_guard done(mutex_);
    write_summary(dir, summary);
    current_.clear();
  });
}

json EditorRuns::list() const {
  json runs = json::array();
  std::error_code ec;
  if (!fs::is_directory(runs_, ec)) return runs;
  for (const fs::directory_entry& entry : fs::directory_iterator(runs_, ec)) {
    const std::string id = entry.path().filename().string();
    // run.json exists once start() has returned (events.jsonl only once the thread began).
    if (!is_run_id(id) || !fs::is_regular_file(entry.path() / "run.json", ec)) continue;
    std::ifstream in(entry.path() / "run.json");
    json run = json::parse(in, nullptr, false);
    if (!run.is_object()) continue;
    run["id"] = id;
    runs.push_back(std::move(run));
  }
  std::sort(runs.begin(), runs.end(),
            [](const json& a, const json& b) { return a["id"] > b["id"]; });
  return runs;
}

std::shared_ptr<EventLog> EditorRuns::events(const std::string& wanted) {
  std::lock_guard lock(mutex_);
  const std::string id = wanted.empty() ? latest_ : wanted;
  if (const auto it = logs_.find(id); it != logs_.end()) return it->second;
  std::error_code ec;
  if (!is_run_id(id) || !fs::is_regular_file(runs_ / id / "events.jsonl", ec)) return nullptr;
  // A finished run (or one from an earlier server): its log read back once.
  auto log = std::make_shared<EventLog>();
  MonitorFeed feed(cache_, layers_, log);
  std::ifstream in(runs_ / id / "events.jsonl");
  for (std::string line; std::getline(in, line);) {
    json event = json::parse(line, nullptr, false);
    if (event.is_object()) feed.record(std::move(event));
  }
  log->close();
  logs_[id] = log;
  return log;
}

}  // namespace cloudforge::viewer::detail
