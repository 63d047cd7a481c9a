// Serving the browser front end from the CLI.
#include "viewer_session.hpp"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "cloudforge/core/error.hpp"
#include "signal_cleanup.hpp"

namespace cloudforge::cli {
namespace {

std::atomic<bool> g_stop_serving{false};
extern "C" void on_stop_serving(int) {
  g_stop_serving = true;
}

}  // namespace

void add_serve_options(CLI::App* sub, ServeCliOptions& o) {
  sub->add_option("--port", o.port, "TCP port (0: any free port)")
      ->capture_default_str()
      ->check(CLI::Range(0, 65535));
  sub->add_option("--host", o.host,
                  "Address to listen on; anything but loopback exposes the files to the network")
      ->capture_default_str();
  sub->add_option("--point-budget", o.point_budget,
                  "Points sent whole; larger clouds are streamed as an LOD octree (points)")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1000}, std::size_t{1} << 31));
}

void add_face_budget_option(CLI::App* sub, ServeCliOptions& o) {
  sub->add_option("--face-budget", o.face_budget,
                  "Faces sent alone; larger meshes show a coarse version first, then the full one")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1000}, std::size_t{1} << 31));
}

void add_color_option(CLI::App* sub, ServeCliOptions& o) {
  sub->add_option("--color", o.color,
                  "First colour mode: rgb, height, normal, solid or a field name such as "
                  "cluster_id (label fields get one colour per value)");
}

std::string color_mode_from_flag(
    const std::string& word,
    const std::vector<std::shared_ptr<const viewer::LoadedLayer>>* layers) {
  if (word.empty() || word == "auto") return "";
  for (std::string_view builtin : viewer::kBuiltInColorModes) {
    if (word == builtin) return word;
  }
  const std::string name = word.starts_with("field:") ? word.substr(6) : word;
  if (name.empty()) throw InvalidArgument("--color", "'field:' needs a field name");
  if (!layers) return "field:" + name;
  std::string listing;
  for (const auto& layer : *layers) {
    std::string fields;
    for (const viewer::ScalarField& f : layer->layout.fields) {
      if (f.name == name) return "field:" + name;
      fields += (fields.empty() ? "" : ", ") + f.name;
    }
    listing += (listing.empty() ? "" : "; ") + layer->name + ": " +
               (fields.empty() ? std::string("no fields") : fields);
  }
  throw InvalidArgument("--color", "no field '" + name + "' (" + listing +
                                       "); give rgb, height, normal, solid or a field name");
}

viewer::ServerOptions server_options(const ServeCliOptions& o, const std::string& mode) {
  if (o.host.empty()) {
    throw InvalidArgument("--host", "empty: give an address such as 127.0.0.1 or 0.0.0.0");
  }
  viewer::ServerOptions options;
  options.host = o.host;
  options.port = o.port;
  options.mode = mode;
  options.color_mode = color_mode_from_flag(o.color, nullptr);  // view checks the fields too
  options.web_dir = viewer::find_web_dir();
  if (!viewer::is_loopback_host(o.host)) {
    std::fprintf(stderr,
                 "cloudforge: warning: listening on %s: anyone who can reach this machine can read "
                 "the served files (no authentication)\n",
                 o.host.c_str());
  }
  return options;
}

void start_and_announce(viewer::ViewerServer& server, const std::string& what) {
  server.start();
  std::printf("cloudforge: %s at %s (Ctrl-C to stop)\n", what.c_str(), server.url().c_str());
  std::fflush(stdout);
}

void wait_for_interrupt() {
  g_stop_serving = false;
  std::signal(SIGINT, on_stop_serving);
  std::signal(SIGTERM, on_stop_serving);
  while (!g_stop_serving) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  install_signal_cleanup();  // back to the handlers every command has
}

void stop_or_exit(viewer::ViewerServer& server, int exit_code) {
  // A client that keeps sending header lines holds its worker inside httplib, and stop() joins
  // every worker: give them kStopGrace, then leave without them.
  constexpr auto kStopGrace = std::chrono::seconds(3);
  std::atomic<bool> stopped{false};
  std::thread stopper([&] {
    server.stop();
    stopped = true;
  });
  const auto deadline = std::chrono::steady_clock::now() + kStopGrace;
  while (!stopped && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!stopped) {
    std::fprintf(stderr, "cloudforge: note: clients still connected; stopping without them\n");
    std::fflush(nullptr);
    std::_Exit(exit_code);
  }
  stopper.join();
}

int serve_until_interrupted(viewer::ViewerServer& server, const std::string& what) {
  start_and_announce(server, what);
  wait_for_interrupt();
  stop_or_exit(server, 0);
  return 0;
}

}  // namespace cloudforge::cli
