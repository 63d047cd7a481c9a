#pragma once
// The HTTP server behind `cloudforge view`, `serve`, `monitor` and `run --monitor`: the built
// front end, layer info and binary geometry, LOD nodes, a folder browser under --root, and run
// events as server-sent events. cpp-httplib stays inside the implementation.
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include "cloudforge/viewer/event_log.hpp"
#include "cloudforge/viewer/layer_store.hpp"

namespace cloudforge::viewer {

struct ServerOptions {
  std::string host = "127.0.0.1";     // loopback unless the user asks otherwise
  int port = 0;                       // 0: any free port
  std::filesystem::path web_dir;      // the built front end (index.html, app.js)
  std::filesystem::path browse_root;  // `serve --root`: files under it may be listed and opened
  std::string mode = "view";          // "view", "serve" or "monitor": what the page opens with
  // `serve --root`: the pipeline editor's API (stages, validate, open/save, run). Its POSTs that
  // change state need the per-server token url() carries, sent as X-Cloudforge-Token.
  bool editor = false;
  // The page's first colour mode: "" (auto), rgb, height, normal, solid or field:NAME (a layer
  // without it falls back as the viewer's menu does).
  std::string color_mode;
  // Limits against hostile or broken clients (the defaults are far above what a browser needs).
  std::size_t max_connections = 256;         // connections served at once; more wait for a worker
  std::size_t max_event_streams = 32;        // open /api/events streams; more get 503
  std::size_t max_request_body = 64 * 1024;  // bytes; larger request bodies get 413
  std::chrono::milliseconds idle_timeout{5000};   // a connection silent this long (mid-request
                                                  // or between requests) is closed
  std::size_t max_requests_per_connection = 100;  // keep-alive requests before a close
};

class ViewerServer {
 public:
  // `events` may be null (no monitor).
  ViewerServer(ServerOptions options, std::shared_ptr<LayerStore> layers,
               std::shared_ptr<EventLog> events = nullptr);
  ~ViewerServer();
  ViewerServer(const ViewerServer&) = delete;
  ViewerServer& operator=(const ViewerServer&) = delete;

  // Binds (SO_REUSEADDR only: a port in use is refused, never shared) and serves on a background
  // thread; returns the port. On a loopback host, requests whose Host header is not a loopback
  // name get 421 (DNS rebinding). Throws IoError when the address cannot be bound and
  // InvalidArgument when the host is empty, web_dir holds no index.html or color_mode is none of
  // the forms above. Every request needs exactly one Host header (400); a POST from another
  // site's page (Origin) gets 403; binary and static bodies honour a single byte range (206, 416
  // past the end; several: whole body).
  int start();
  // Blocks until stop() (from another thread or a signal handler's watcher).
  void wait();
  void stop();
  // The page's address; with the editor, "?token=..." that the page sends back.
  std::string url() const;
  // The editor's random token (128 bits, hex), made by start(); "" without the editor.
  std::string token() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The built front end: $CLOUDFORGE_WEB_DIR, else PREFIX/share/cloudforge/web beside the
// executable (PREFIX/bin: an installed one), else the build tree's bundle. Throws IoError
// naming what was tried.
std::filesystem::path find_web_dir();

// True for "localhost" and addresses (inet_pton) in 127.0.0.0/8 or ::1 (also v4-mapped);
// false for names such as "127.0.0.1.nip.io" and for "".
bool is_loopback_host(std::string_view host);

// The colour modes every layer offers the page (one may fall back when it lacks the data).
inline constexpr std::string_view kBuiltInColorModes[] = {"rgb", "height", "normal", "solid"};

// True for a ServerOptions::color_mode: "", "auto", a built-in mode or field:NAME (NAME not
// empty).
bool is_color_mode(std::string_view mode);

}  // namespace cloudforge::viewer
