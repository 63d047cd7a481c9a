#pragma once
// What `view`, `serve`, `monitor` and `run --monitor` share: host/port options, the loopback
// warning, the printed URL and serving until Ctrl-C.
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli_context.hpp"
#include "cloudforge/viewer/server.hpp"

namespace cloudforge::cli {

struct ServeCliOptions {
  std::string host = "127.0.0.1";
  int port = 0;
  std::size_t point_budget = viewer::kDefaultPointBudget;
  std::size_t face_budget = viewer::kDefaultFaceBudget;  // --face-budget (view and serve)
  std::string color;  // --color: the page's first colour mode ("" = auto)
};

void add_serve_options(CLI::App* sub, ServeCliOptions& o);
// --color MODE (view and serve: the pages that show layers).
void add_color_option(CLI::App* sub, ServeCliOptions& o);
// --face-budget N: meshes with more faces are sent as a coarse mesh first, then whole.
void add_face_budget_option(CLI::App* sub, ServeCliOptions& o);

// The page's colour mode for `--color WORD`: "" (auto), a built-in mode as is, or field:NAME for
// a field name (field:NAME is also taken, for a field named like a built-in mode). With
// `layers`, NAME must be a field of one of them, else InvalidArgument listing their fields;
// without (serve: files are opened later), any name.
std::string color_mode_from_flag(
    const std::string& word, const std::vector<std::shared_ptr<const viewer::LoadedLayer>>* layers);

// Server options for `o` (finding the built front end); warns on stderr when the host is not
// loopback.
viewer::ServerOptions server_options(const ServeCliOptions& o, const std::string& mode);

// Starts `server`, prints its URL on stdout and serves until SIGINT/SIGTERM or `stop_early`.
// Returns 0.
int serve_until_interrupted(viewer::ViewerServer& server, const std::string& what);
// Starts `server` and prints its URL; the caller stops it.
void start_and_announce(viewer::ViewerServer& server, const std::string& what);
// Blocks until SIGINT/SIGTERM (installs the handlers).
void wait_for_interrupt();
// Stops `server`; when clients hold it open for more than a few seconds (a client dripping
// header bytes), exits the process with `exit_code` instead of waiting for them.
void stop_or_exit(viewer::ViewerServer& server, int exit_code);

}  // namespace cloudforge::cli
