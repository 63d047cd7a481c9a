// cpp-httplib routes for the viewer, the folder browser and the run monitor.
#include "cloudforge/viewer/server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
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

// Route ids are \d+, so only overflow can fail here.
std::size_t parse_index(const std::string& text) {
  try {
    return std::stoul(text);
  } catch (const std::exception&) {
    const std::string shown = text.size() > 24 ? text.substr(0, 24) + "..." : text;
    throw InvalidArgument("id", "no such id: " + shown);
  }
}

// Only SO_REUSEADDR: httplib's default also sets SO_REUSEPORT, which lets a second server share a
// port that is already in use instead of refusing it.
void reuse_address_only(socket_t sock) {
  int yes = 1;
  ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
}

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

// Every absolute path in `message` (a token starting with '/') becomes relative to `root` when it
// lies under it, else its file name, so error bodies never show where the server's files live.
std::string without_absolute_paths(const std::string& message, const fs::path& root) {
  std::string root_prefix;
  if (!root.empty()) {
    std::error_code ec;
    const fs::path canonical = fs::weakly_canonical(root, ec);
    root_prefix = (ec ? root : canonical).string();
    if (!root_prefix.empty() && root_prefix.back() != '/') root_prefix += '/';
  }
  std::string out;
  std::size_t i = 0;
  while (i < message.size()) {
    const bool token_start =
        i == 0 || std::string_view(" \t'\"([").find(message[i - 1]) != std::string_view::npos;
    if (message[i] != '/' || !token_start) {
      out += message[i++];
      continue;
    }
    std::size_t end = i;
    while (end < message.size() &&
           std::string_view(" \t'\")]:").find(message[end]) == std::string_view::npos) {
      ++end;
    }
    const std::string path = message.substr(i, end - i);
    if (!root_prefix.empty() && path.rfind(root_prefix, 0) == 0) {
      out += path.substr(root_prefix.size());
    } else if (!root_prefix.empty() && path + "/" == root_prefix) {
      out += ".";
    } else {
      out += fs::path(path).filename().string();
    }
    i = end;
  }
  return out;
}

bool is_loopback_v4(std::string_view host) {
  in_addr v4{};
  return ::inet_pton(AF_INET, std::string(host).c_str(), &v4) == 1 &&
         (ntohl(v4.s_addr) >> 24) == 127;
}

}  // namespace

struct ViewerServer::Impl {
  ServerOptions options;
  std::shared_ptr<LayerStore> layers;
  std::shared_ptr<EventLog> events;
  httplib::Server http;
  std::thread thread;
  int port = 0;

  // An error message as the page may see it: paths relative to the browse root (or file names).
  std::string public_message(const std::string& message) const {
    return without_absolute_paths(message, options.browse_root);
  }

  // Runs `body`, turning every exception into a JSON error response without server paths.
  template <typename Body>
  void guarded(httplib::Response& res, Body body) {
    try {
      body();
    } catch (const InvalidArgument& e) {
      send_error(res, 404, public_message(e.what()));
    } catch (const Error& e) {
      send_error(res, 422, public_message(e.what()));
    } catch (const std::bad_alloc&) {
      send_error(res, 507, "out of memory");
    } catch (const fs::filesystem_error& e) {
      send_error(res, 500, public_message(e.code().message() + " (" + e.path1().string() + ")"));
    } catch (const std::exception& e) {
      send_error(res, 400, public_message(e.what()));
    }
  }

  // A GET route whose handler runs inside guarded().
  void get(const std::string& pattern, httplib::Server::Handler handler) {
    http.Get(pattern, [this, handler = std::move(handler)](const httplib::Request& req,
                                                           httplib::Response& res) {
      guarded(res, [&] { handler(req, res); });
    });
  }

  // Names a browser may use for this server: DNS rebinding (evil.example resolving to 127.0.0.1)
  // must not let another site's page read the served files, so a loopback bind answers only
  // requests addressed to a loopback name.
  bool host_allowed(const std::string& header) const {
    const std::string host = lower(header);
    const std::string port_suffix = ":" + std::to_string(port);
    for (std::string name : {std::string("127.0.0.1"), std::string("localhost"),
                             std::string("[::1]"), lower(options.host)}) {
      if (name.find(':') != std::string::npos && name.front() != '[') name = "[" + name + "]";
      if (host == name || host == name + port_suffix) return true;
    }
    return false;
  }

  void routes() {
    http.set_socket_options(reuse_address_only);
    http.set_default_headers({{"X-Content-Type-Options", "nosniff"}});
    http.new_task_queue = [] { return new httplib::ThreadPool(kServerThreads); };
    // httplib's own fallback would put e.what() in an EXCEPTION_WHAT header.
    http.set_exception_handler([](const httplib::Request&, httplib::Response& res,
                                  std::exception_ptr) { send_error(res, 500, "internal error"); });
    if (is_loopback_host(options.host)) {
      http.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
        if (host_allowed(req.get_header_value("Host"))) {
          return httplib::Server::HandlerResponse::Unhandled;
        }
        send_error(res, 421,
                   "wrong Host header: use http://127.0.0.1:" + std::to_string(port) +
                       "/ or http://localhost:" + std::to_string(port) + "/");
        return httplib::Server::HandlerResponse::Handled;
      });
    }

    get("/api/config", [this](const httplib::Request&, httplib::Response& res) {
      send_json(res, {{"mode", options.mode},
                      {"browse", !options.browse_root.empty()},
                      {"monitor", events != nullptr},
                      {"point_budget", layers->point_budget()}});
    });
    get("/api/layers", [this](const httplib::Request&, httplib::Response& res) {
      send_json(res, layers->list());
    });
    get(R"(/api/layers/(\d+)/info)", [this](const httplib::Request& req, httplib::Response& res) {
      auto layer = layers->get(parse_index(req.matches[1]));
      json info = layer->info;
      info["id"] = parse_index(req.matches[1]);
      send_json(res, info);
    });
    get(R"(/api/layers/(\d+)/points\.bin)",
        [this](const httplib::Request& req, httplib::Response& res) {
          auto layer = layers->get(parse_index(req.matches[1]));
          if (layer->lod) return send_error(res, 409, "streamed by LOD: fetch lod.json and nodes");
          send_bytes(res, layer, layer->points_blob);
        });
    get(R"(/api/layers/(\d+)/triangles\.bin)",
        [this](const httplib::Request& req, httplib::Response& res) {
          auto layer = layers->get(parse_index(req.matches[1]));
          send_bytes(res, layer, layer->triangles_blob);
        });
    get(R"(/api/layers/(\d+)/lod\.json)",
        [this](const httplib::Request& req, httplib::Response& res) {
          send_json(res, lod_hierarchy_json(*layers->get(parse_index(req.matches[1]))));
        });
    get(R"(/api/layers/(\d+)/lod/(\d+)\.bin)", [this](const httplib::Request& req,
                                                      httplib::Response& res) {
      auto layer = layers->get(parse_index(req.matches[1]));
      const std::size_t node = parse_index(req.matches[2]);
      if (!layer->lod || node >= layer->lod->nodes.size()) {
        return send_error(res, 404, "no such LOD node");
      }
      const LodNode& n = layer->lod->nodes[node];
      const std::span<const std::uint32_t> ids(layer->lod->indices.data() + n.begin,
                                               n.point_count());
      auto blob =
          std::make_shared<std::vector<std::byte>>(encode_points(layer->cloud, ids, layer->layout));
      send_bytes(res, blob, *blob);
    });
    if (!options.browse_root.empty()) browse_routes();
    if (events) event_routes();
    get(".*",
        [this](const httplib::Request& req, httplib::Response& res) { static_file(req, res); });
  }

  void browse_routes() {
    get("/api/files", [this](const httplib::Request& req, httplib::Response& res) {
      const std::string rel = req.get_param_value("path");
      const auto dir = resolve_under_root(options.browse_root, rel);
      if (!dir || !fs::is_directory(*dir))
        return send_error(res, 404, "no such folder under the root");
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
      guarded(res, [&] {
        const std::string rel = req.get_param_value("path");
        const auto file = resolve_under_root(options.browse_root, rel);
        if (!file || !fs::is_regular_file(*file) || !viewable_extension(*file)) {
          return send_error(res, 404, "no such viewable file under the root");
        }
        send_json(res, {{"id", layers->add(*file, rel)}});
      });
    });
  }

  void event_routes() {
    get("/api/events", [this](const httplib::Request&, httplib::Response& res) {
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
  if (s.options.host.empty()) {
    throw InvalidArgument("host", "empty: give an address such as 127.0.0.1 or 0.0.0.0");
  }
  s.routes();
  const std::string where = s.options.host + ":" + std::to_string(s.options.port);
  if (s.options.port == 0) {
    s.port = s.http.bind_to_any_port(s.options.host);
  } else {
    s.port = s.http.bind_to_port(s.options.host, s.options.port) ? s.options.port : -1;
  }
  if (s.port <= 0) {
    throw IoError(where,
                  "cannot listen there (port already in use, or not an address of this "
                  "machine)");
  }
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
  if (lower(std::string(host)) == "localhost") return true;
  in6_addr v6{};
  if (::inet_pton(AF_INET6, std::string(host).c_str(), &v6) == 1) {
    return IN6_IS_ADDR_LOOPBACK(&v6) || (IN6_IS_ADDR_V4MAPPED(&v6) && v6.s6_addr[12] == 127);
  }
  return is_loopback_v4(host);
}

}  // namespace cloudforge::viewer
