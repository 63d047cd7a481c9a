// `cloudforge monitor`: a run folder's events replayed (and followed) in the browser monitor.
#include <atomic>
#include <filesystem>
#include <string>
#include <thread>

#include "cli_context.hpp"
#include "cloudforge/core/error.hpp"
#include "cloudforge/viewer/monitor_feed.hpp"
#include "viewer_session.hpp"

namespace cloudforge::cli {

namespace fs = std::filesystem;

Runner add_monitor_command(CLI::App& app, const GlobalOptions&) {
  struct Options {
    std::string run_dir;
    ServeCliOptions serve;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "monitor", "Reopen a run folder's events in the browser monitor (follows a live run)");
  sub->add_option("rundir", o->run_dir, "Run folder (run --workdir): events.jsonl, previews/")
      ->required();
  add_serve_options(sub, o->serve);
  return [o]() {
    const fs::path run_dir = o->run_dir;
    if (!fs::is_regular_file(run_dir / "events.jsonl")) {
      throw IoError(o->run_dir, "not a run folder (no events.jsonl)");
    }
    auto layers = std::make_shared<viewer::LayerStore>(o->serve.point_budget);
    auto log = std::make_shared<viewer::EventLog>();
    viewer::MonitorFeed feed(run_dir, layers, log);
    std::atomic<bool> stop{false};
    std::atomic<bool> follow_failed{false};
    std::thread follower([&] {
      try {
        viewer::follow_event_file(run_dir, feed, stop);
      } catch (const Error& e) {
        // The events read so far stay on the page; the exit code reports the bad log.
        print_error(e.what());
        follow_failed = true;
        log->close();
      }
    });
    viewer::ViewerServer server(server_options(o->serve, "monitor"), layers, log);
    try {
      start_and_announce(server, "monitor of " + run_dir.string());
    } catch (...) {
      stop = true;
      follower.join();
      throw;
    }
    wait_for_interrupt();
    stop = true;
    follower.join();
    stop_or_exit(server, follow_failed ? 1 : 0);
    return follow_failed ? 1 : 0;
  };
}

}  // namespace cloudforge::cli
