// cpp-httplib routes for the viewer, the folder browser and the run monitor.
#include "cloudforge/viewer/server.hpp"

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include <httplib.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/format.hpp"
#include "cloudforge/viewer/path_safety.hpp"

namespace cloudforge::viewer {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr std::size_t kServerThreads = 32;  // browsers keep several connections plus the SSE one

void send_json(httplib::Response& res, const json& body, int status = 200) {
  res.status = status;
  res.set_header("Cache-Control", "no-store");
  res.set_content(body.dump(), "application/json");
}

void send_error(httplib::Response& res, int status, const std::string& message) {
  send_json(res, {{"error", message}}, status);
}

// Serves bytes owned by `owner` without copying them.
template <typename Owner>
void send_bytes(httplib::Response& res, std::shared_ptr<Owner> owner,
                const std::vector<std::byte>& bytes) {
  res.set_header("Cache-Control", "no-store");
  const char* data = reinterpret_cast<const char*>(bytes.data());
  res.set_content_provider(bytes.size(), "application/octet-stream",
                           [owner, data](std::size_t offset, std::size_t length,
                                         httplib::DataSink& sink) {
                             return sink.write(data + offset, length);
                           });
}

std::string read_whole_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

bool viewable_extension(const fs::path& path) {
  try {
    format_from_extension(path.string());
    return true;
  } catch (const Error&) {
    return false;
  }
}

std::size_t parse_index(const std::string& text) { return std::stoul(text); }

}  // namespace

struct ViewerServer::Impl {
  ServerOptions options;
  std::shared_ptr<LayerStore> layers;
  std::shared_ptr<EventLog> events;
  httplib::Server http;
  std::thread thread;
  int port = 0;

  // Runs `body`, turning library errors into JSON error responses.
  template <typename Body>
  void guarded(httplib::Response& res, Body body) {
    try {
      body();
    } catch (const InvalidArgument& e) {
      send_error(res, 404, e.what());
    } catch (const Error& e) {
      send_error(res, 422, e.what());
    } catch (const std::bad_alloc&) {
      send_error(res, 507, "out of memory");
    } catch (const std::exception& e) {
      send_error(res, 400, e.what());
    }
  }

  void routes() {
    http.set_default_headers({{"X-Content-Type-Options", "nosniff"}});
    http.new_task_queue = [] { return new httplib::ThreadPool(kServerThreads); };

    http.Get("/api/config", [this](const httplib::Request&, httplib::Response& res) {
      send_json(res, {{"mode", options.mode},
                      {"browse", !options.browse_root.empty()},
                      {"monitor", events != nullptr},
                      {"point_budget", layers->point_budget()}});
    });
    http.Get("/api/layers", [this](const httplib::Request&, httplib::Response& res) {
      send_json(res, layers->list());
    });
    http.Get(R"(/api/layers/(\d+)/info)", [this](const httplib::Request& req,
                                                 httplib::Response& res) {
      guarded(res, [&] {
        auto layer = layers->get(parse_index(req.matches[1]));
        json info = layer->info;
        info["id"] = parse_index(req.matches[1]);
        send_json(res, info);
      });
    });
    http.Get(R"(/api/layers/(\d+)/points\.bin)", [this](const httplib::Request& req,
                                                        httplib::Response& res) {
      guarded(res, [&] {
        auto layer = layers->get(parse_index(req.matches[1]));
        if (layer->lod) return send_error(res, 409, "streamed by LOD: fetch lod.json and nodes");
        send_bytes(res, layer, layer->points_blob);
      });
    });
    http.Get(R"(/api/layers/(\d+)/triangles\.bin)", [this](const httplib::Request& req,
                                                           httplib::Response& res) {
      guarded(res, [&] {
        auto layer = layers->get(parse_index(req.matches[1]));
        send_bytes(res, layer, layer->triangles_blob);
      });
    });
    http.Get(R"(/api/layers/(\d+)/lod\.json)", [this](const httplib::Request& req,
                                                      httplib::Response& res) {
      guarded(res, [&] { send_json(res, lod_hierarchy_json(*layers->get(parse_index(req.matches[1])))); });
    });
    http.Get(R"(/api/layers/(\d+)/lod/(\d+)\.bin)", [this](const httplib::Request& req,
                                                           httplib::Response& res) {
      guarded(res, [&] {
        auto layer = layers->get(parse_index(req.matches[1]));
        const std::size_t node = parse_index(req.matches[2]);
        if (!layer->lod || node >= layer->lod->nodes.size()) {
          return send_error(res, 404, "no such LOD node");
        }
        const LodNode& n = layer->lod->nodes[node];
        const std::span<const std::uint32_t> ids(layer->lod->indices.data() + n.begin,
                                                 n.point_count());
        auto blob = std::make_shared<std::vector<std::byte>>(
            encode_points(layer->cloud, ids, layer->layout));
        send_bytes(res, blob, *blob);
      });
    });
    if (!options.browse_root.empty()) browse_routes();
    if (events) event_routes();
    http.Get(".*", [this](const httplib::Request& req, httplib::Response& res) { static_file(req, res); });
  }

  void browse_routes() {
    http.Get("/api/files", [this](const httplib::Request& req, httplib::Response& res) {
      const std::string rel = req.get_param_value("path");
      const auto dir = resolve_under_root(options.browse_root, rel);
      if (!dir || !fs::is_directory(*dir)) return send_error(res, 404, "no such folder under the root");
      json dirs = json::array(), files = json::array();
      for (const fs::directory_entry& entry : fs::directory_iterator(*dir)) {
        const fs::path name = entry.path().filename();
        const std::string child = (fs::path(rel) / name).generic_string();
        // Symlinks out of the root are not listed at all.
        const auto target = resolve_under_root(options.browse_root, child);
        if (!target) continue;
        if (fs::is_directory(*target)) {
          dirs.push_back(name.string());
        } else if (fs::is_regular_file(*target) && viewable_extension(name)) {
          files.push_back({{"name", name.string()}, {"bytes", fs::file_size(*target)}});
        }
      }
      std::sort(dirs.begin(), dirs.end());
      std::sort(files.begin(), files.end(), [](const json& a, const json& b) { return a["name"] < b["name"]; });
      send_json(res, {{"path", rel}, {"dirs", dirs}, {"files", files}});
    });
    http.Post("/api/open", [this](const httplib::Request& req, httplib::Response& res) {
      const std::string rel = req.get_param_value("path");
      const auto file = resolve_under_root(options.browse_root, rel);
      if (!file || !fs::is_regular_file(*file) || !viewable_extension(*file)) {
        return send_error(res, 404, "no such viewable file under the root");
      }
      guarded(res, [&] { send_json(res, {{"id", layers->add(*file, rel)}}); });
    });
  }

  void event_routes() {
    http.Get("/api/events", [this](const httplib::Request&, httplib::Response& res) {
      res.set_header("Cache-Control", "no-store");
      auto next = std::make_shared<std::size_t>(0);
      auto log = events;
      res.set_chunked_content_provider(
          "text/event-stream", [log, next](std::size_t, httplib::DataSink& sink) {
            const auto batch = log->wait_since(*next, std::chrono::milliseconds(500));
            for (const std::string& e : batch) {
              const std::string message = "data: " + e + "\n\n";
              if (!sink.write(message.data(), message.size())) return false;
            }
            *next += batch.size();
            if (batch.empty()) {
              // The page closes its EventSource on `end`, so a finished run is not replayed.
              const std::string message =
                  log->closed() ? "event: end\ndata: {}\n\n" : ": keep-alive\n\n";
              if (!sink.write(message.data(), message.size())) return false;
              if (log->closed()) sink.done();
            }
            return true;
          });
    });
  }

  void static_file(const httplib::Request& req, httplib::Response& res) {
    if (req.path.rfind("/api/", 0) == 0) return send_error(res, 404, "no such API");
    const std::string path = req.path == "/" ? "/index.html" : req.path;
    const auto file = resolve_under_root(options.web_dir, path);
    if (!file || !fs::is_regular_file(*file)) return send_error(res, 404, "not found");
    res.set_header("Cache-Control", "no-cache");
    res.set_content(read_whole_file(*file), std::string(content_type_for(*file)));
  }
};

ViewerServer::ViewerServer(ServerOptions options, std::shared_ptr<LayerStore> layers,
                           std::shared_ptr<EventLog> events)
    : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
  impl_->layers = std::move(layers);
  impl_->events = std::move(events);
}

ViewerServer::~ViewerServer() { stop(); }

int ViewerServer::start() {
  Impl& s = *impl_;
  if (!fs::is_regular_file(s.options.web_dir / "index.html")) {
    throw InvalidArgument("web_dir", s.options.web_dir.string() + " holds no index.html");
  }
  if (!s.options.browse_root.empty() && !fs::is_directory(s.options.browse_root)) {
    throw IoError(s.options.browse_root.string(), "not a folder");
  }
  s.routes();
  const std::string where = s.options.host + ":" + std::to_string(s.options.port);
  if (s.options.port == 0) {
    s.port = s.http.bind_to_any_port(s.options.host);
  } else {
    s.port = s.http.bind_to_port(s.options.host, s.options.port) ? s.options.port : -1;
  }
  if (s.port <= 0) throw IoError(where, "cannot listen there (address in use or not local?)");
  s.thread = std::thread([&s] { s.http.listen_after_bind(); });
  return s.port;
}

void ViewerServer::wait() {
  if (impl_->thread.joinable()) impl_->thread.join();
}

void ViewerServer::stop() {
  if (!impl_ || !impl_->thread.joinable()) return;
  if (impl_->events) impl_->events->close();  // lets event streams finish
  impl_->http.stop();
  impl_->thread.join();
}

std::string ViewerServer::url() const {
  const std::string& host = impl_->options.host;
  const bool v6 = host.find(':') != std::string::npos;
  return "http://" + (v6 ? "[" + host + "]" : host) + ":" + std::to_string(impl_->port) + "/";
}

fs::path find_web_dir() {
  std::vector<fs::path> tried;
  if (const char* env = std::getenv("CLOUDFORGE_WEB_DIR"); env && *env) tried.emplace_back(env);
#ifdef CLOUDFORGE_WEB_BUILD_DIR
  tried.emplace_back(CLOUDFORGE_WEB_BUILD_DIR);
#endif
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) tried.push_back(exe.parent_path().parent_path() / "share" / "cloudforge" / "web");
  std::string list;
  for (const fs::path& dir : tried) {
    if (fs::is_regular_file(dir / "index.html", ec)) return dir;
    list += (list.empty() ? "" : ", ") + dir.string();
  }
  throw IoError("web front end", "not built (looked in " + list +
                                     "); run scripts/setup.sh (nodejs, npm) and rebuild");
}

bool is_loopback_host(std::string_view host) {
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

}  // namespace cloudforge::viewer
