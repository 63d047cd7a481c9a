// cpp-httplib routes for the viewer, the folder browser and the run monitor.
#include "cloudforge/viewer/server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <charconv>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <thread>

#include <httplib.h>

#include "byte_range.hpp"
#include "cloudforge/core/error.hpp"
#include "cloudforge/io/format.hpp"
#include "cloudforge/viewer/coarse_mesh.hpp"
#include "cloudforge/viewer/path_safety.hpp"
#include "connection_pool.hpp"
#include "editor_routes.hpp"
#include "http_json.hpp"

namespace cloudforge::viewer {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using detail::send_error;
using detail::send_json;

// Serves `size` bytes at `data`, kept alive by `owner`, without copying them; a single byte range
// is clamped to them (206), one past their end is 416, anything else gets them whole.
void send_bytes(const httplib::Request& req, httplib::Response& res,
                std::shared_ptr<const void> owner, const char* data, std::size_t size,
                const std::string& type, const char* caching) {
  const detail::ByteRangeAnswer range = detail::answer_range(req.get_header_value("Range"), size);
  res.set_header("Accept-Ranges", "bytes");
  if (range.kind == detail::ByteRangeAnswer::Kind::Unsatisfiable) {
    res.set_header("Content-Range", range.content_range());
    return send_error(res, 416,
                      "range not satisfiable: the body has " + std::to_string(size) + " bytes");
  }
  res.set_header("Cache-Control", caching);
  // httplib takes a provider of length 0 for one of unknown length and calls it forever.
  if (range.length == 0) return res.set_content(std::string(), type);
  if (range.kind == detail::ByteRangeAnswer::Kind::Part) {
    res.status = range.status();
    res.set_header("Content-Range", range.content_range());
  }
  const char* first = data + range.offset;
  res.set_content_provider(static_cast<std::size_t>(range.length), type,
                           [owner = std::move(owner), first](std::size_t offset, std::size_t length,
                                                             httplib::DataSink& sink) {
                             return sink.write(first + offset, length);
                           });
}

void send_blob(const httplib::Request& req, httplib::Response& res,
               std::shared_ptr<const void> owner, const std::vector<std::byte>& bytes) {
  send_bytes(req, res, std::move(owner), reinterpret_cast<const char*>(bytes.data()), bytes.size(),
             "application/octet-stream", "no-store");
}

// Event streams each hold a connection worker, so their number is bounded; a slot is given back
// when the response (and the stream's provider holding the slot) is destroyed.
class StreamSlots {
 public:
  explicit StreamSlots(std::size_t limit) : limit_(limit) {}
  std::shared_ptr<void> try_acquire() {
    if (open_.fetch_add(1) >= limit_) {
      open_.fetch_sub(1);
      return nullptr;
    }
    return std::shared_ptr<void>(this, [](StreamSlots* slots) { slots->open_.fetch_sub(1); });
  }

 private:
  std::size_t limit_;
  std::atomic<std::size_t> open_{0};
};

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
std::string without_absolute_paths(const std::string& original, const fs::path& root) {
  std::string root_prefix;
  if (!root.empty()) {
    std::error_code ec;
    const fs::path canonical = fs::weakly_canonical(root, ec);
    root_prefix = (ec ? root : canonical).string();
    if (!root_prefix.empty() && root_prefix.back() != '/') root_prefix += '/';
  }
  // The root is cut wherever it appears first: a token ends at a space, a path need not.
  std::string message = original;
  for (std::size_t at;
       !root_prefix.empty() && (at = message.find(root_prefix)) != std::string::npos;) {
    message.erase(at, root_prefix.size());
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
  std::unique_ptr<StreamSlots> stream_slots;
  socket_t listening_socket = INVALID_SOCKET;
  bool loopback = true;                  // bound to a loopback address (Host names checked)
  std::vector<std::string> host_names;   // lower-case Host values answered on loopback
  std::vector<std::string> own_origins;  // "http://NAME:PORT" of our own page
  std::string token;                     // the editor's; "" without it
  std::unique_ptr<detail::EditorRoutes> editor;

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
    return std::find(host_names.begin(), host_names.end(), lower(header)) != host_names.end();
  }

  // A page on another site may send a POST here (a "simple" cross-origin request needs no
  // preflight); only our own page (scheme, name and this port: http://localhost alone is a
  // page on port 80), or a client that sends no Origin, may open files.
  bool origin_allowed(const httplib::Request& req) const {
    if (req.method != "POST" || !req.has_header("Origin")) return true;
    if (req.get_header_value_count("Origin") != 1) return false;  // the first must not decide
    const std::string origin = lower(req.get_header_value("Origin"));
    if (std::find(own_origins.begin(), own_origins.end(), origin) != own_origins.end()) {
      return true;
    }
    return !loopback && origin == "http://" + lower(req.get_header_value("Host"));
  }

  // Once the port is known: the Host values and page origins a loopback server answers to.
  void name_the_server() {
    loopback = is_loopback_host(options.host);
    std::string own = lower(options.host);
    if (own.find(':') != std::string::npos && own.front() != '[') own = "[" + own + "]";
    for (const std::string& name :
         {std::string("127.0.0.1"), std::string("localhost"), std::string("[::1]"), own}) {
      const std::string with_port = name + ":" + std::to_string(port);
      host_names.insert(host_names.end(), {name, with_port});
      own_origins.push_back("http://" + with_port);
    }
  }

  // Content-Length as plain digits (httplib's own parse also takes "+N" and "-1"); nullopt for
  // anything else, saturated past 64 bits.
  static std::optional<std::uint64_t> declared_length(const std::string& text) {
    std::uint64_t length = 0;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), length);
    if (text.empty() || end != text.data() + text.size()) return std::nullopt;
    if (error == std::errc::result_out_of_range) return std::numeric_limits<std::uint64_t>::max();
    return length;
  }

  // Answers `req` with an error and ends its connection: a refused request's body is never
  // read, so what follows it on the connection is not a request either. httplib closes only
  // when the request asked to (so the request, httplib's own object handed out as const, is
  // marked "Connection: close", which httplib then also answers) or when writing fails (so the
  // error body's provider writes it, then reports failure).
  static void refuse(const httplib::Request& req, httplib::Response& res, int status,
                     const std::string& message) {
    auto& headers = const_cast<httplib::Request&>(req).headers;
    headers.erase("Connection");
    headers.emplace("Connection", "close");
    res.status = status;
    res.set_header("Cache-Control", "no-store");
    auto body = std::make_shared<const std::string>(json{{"error", message}}.dump());
    res.set_content_provider(
        body->size(), "application/json",
        [body](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
          sink.write(body->data() + offset, length);
          return false;
        });
  }

  // Checks every request before routing; returns true when it has answered it.
  bool refused_before_routing(const httplib::Request& req, httplib::Response& res) {
    // httplib applies req.ranges to whatever a handler answers, unchecked against the body's
    // size (reading past it); ranges are ours instead (send_bytes), read from the raw header.
    // The Request is httplib's own non-const object, handed to handlers as const.
    const_cast<httplib::Request&>(req).ranges.clear();
    if (req.get_header_value_count("Host") != 1) {
      refuse(req, res, 400, "a request needs exactly one Host header");
      return true;
    }
    if (loopback && !host_allowed(req.get_header_value("Host"))) {
      refuse(req, res, 421,
             "wrong Host header: use http://127.0.0.1:" + std::to_string(port) +
                 "/ or http://localhost:" + std::to_string(port) + "/");
      return true;
    }
    if (!origin_allowed(req)) {
      refuse(req, res, 403, "cross-origin request refused");
      return true;
    }
    if (req.has_header("Transfer-Encoding")) {
      // No route takes a body, so none is read whose length is not declared up front.
      refuse(req, res, 411, "request bodies need a Content-Length (chunked bodies are refused)");
      return true;
    }
    if (req.has_header("Content-Length")) {
      const auto length = declared_length(req.get_header_value("Content-Length"));
      if (req.get_header_value_count("Content-Length") != 1 || !length) {
        refuse(req, res, 400, "Content-Length must be one number");
        return true;
      }
      if (*length > options.max_request_body) {
        refuse(req, res, 413,
               "request body over " + std::to_string(options.max_request_body) + " bytes");
        return true;
      }
    }
    return false;
  }

  void routes() {
    http.set_socket_options([this](socket_t sock) {
      reuse_address_only(sock);
      listening_socket = sock;  // httplib calls this for the listening socket only
    });
    http.set_default_headers({{"X-Content-Type-Options", "nosniff"}});
    http.new_task_queue = [max = options.max_connections] {
      return new detail::ConnectionPool(max);
    };
    http.set_read_timeout(options.idle_timeout);
    http.set_write_timeout(options.idle_timeout);
    // Whole seconds only in httplib, at least one.
    const auto idle_s = std::chrono::duration_cast<std::chrono::seconds>(options.idle_timeout);
    http.set_keep_alive_timeout(std::max<std::time_t>(1, idle_s.count()));
    http.set_keep_alive_max_count(std::max<std::size_t>(1, options.max_requests_per_connection));
    http.set_payload_max_length(options.max_request_body);
    stream_slots = std::make_unique<StreamSlots>(options.max_event_streams);
    // httplib's own fallback would put e.what() in an EXCEPTION_WHAT header.
    http.set_exception_handler([](const httplib::Request&, httplib::Response& res,
                                  std::exception_ptr) { send_error(res, 500, "internal error"); });
    http.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
      return refused_before_routing(req, res) ? httplib::Server::HandlerResponse::Handled
                                              : httplib::Server::HandlerResponse::Unhandled;
    });

    get("/api/config", [this](const httplib::Request&, httplib::Response& res) {
      send_json(res, {{"mode", options.mode},
                      {"browse", !options.browse_root.empty()},
                      {"monitor", events != nullptr},
                      {"editor", editor != nullptr},
                      {"point_budget", layers->point_budget()},
                      {"face_budget", layers->face_budget()},
                      {"color_mode", options.color_mode.empty() ? "auto" : options.color_mode}});
    });
    get("/api/layers", [this](const httplib::Request&, httplib::Response& res) {
      send_json(res, layers->list());
    });
    get(R"(/api/layers/(\d+)/info)", [this](const httplib::Request& req, httplib::Response& res) {
      auto layer = layers->get(parse_index(req.matches[1]));
      json info = layer->info;
      info["id"] = parse_index(req.matches[1]);
      // Ready (waited for) before the page asks for any geometry: it never waits on the full mesh.
      const auto coarse = layers->coarse(parse_index(req.matches[1]));
      info["coarse"] = coarse ? json{{"vertices", coarse->vertices},
                                     {"triangles", coarse->triangles},
                                     {"cell_size", coarse->cell_size}}
                              : json(nullptr);
      send_json(res, info);
    });
    coarse_routes();
    get(R"(/api/layers/(\d+)/points\.bin)",
        [this](const httplib::Request& req, httplib::Response& res) {
          auto layer = layers->get(parse_index(req.matches[1]));
          if (layer->lod) return send_error(res, 409, "streamed by LOD: fetch lod.json and nodes");
          send_blob(req, res, layer, layer->points_blob);
        });
    get(R"(/api/layers/(\d+)/triangles\.bin)",
        [this](const httplib::Request& req, httplib::Response& res) {
          auto layer = layers->get(parse_index(req.matches[1]));
          send_blob(req, res, layer, layer->triangles_blob);
        });
    get(R"(/api/layers/(\d+)/lod\.json)",
        [this](const httplib::Request& req, httplib::Response& res) {
          send_json(res, lod_hierarchy_json(*layers->get(parse_index(req.matches[1]))));
        });
    get(R"(/api/layers/(\d+)/lod/(\d+)\.bin)",
        [this](const httplib::Request& req, httplib::Response& res) {
          auto layer = layers->get(parse_index(req.matches[1]));
          const std::size_t node = parse_index(req.matches[2]);
          if (!layer->lod || node >= layer->lod->nodes.size()) {
            return send_error(res, 404, "no such LOD node");
          }
          const NodeBlob blob = lod_node_blob(layer, node);  // from the mapped cache when kept
          send_bytes(req, res, blob.owner, reinterpret_cast<const char*>(blob.bytes.data()),
                     blob.bytes.size(), "application/octet-stream", "no-store");
        });
    if (!options.browse_root.empty()) browse_routes();
    if (options.editor) {
      editor = std::make_unique<detail::EditorRoutes>(options.browse_root, layers, token);
      editor->add_to(http, [this](httplib::Response& res, const std::function<void()>& body) {
        guarded(res, body);
      });
    }
    if (events || editor) event_routes();
    get(".*",
        [this](const httplib::Request& req, httplib::Response& res) { static_file(req, res); });
  }

  // A big mesh's coarse version (announced in the info), drawn before the full mesh arrives.
  void coarse_routes() {
    for (const std::string part : {"points", "triangles"}) {
      get(R"(/api/layers/(\d+)/coarse/)" + part + R"(\.bin)",
          [this, part](const httplib::Request& req, httplib::Response& res) {
            auto coarse = layers->coarse(parse_index(req.matches[1]));
            if (!coarse) return send_error(res, 404, "no coarse mesh: the layer is sent whole");
            send_blob(req, res, coarse,
                      part == "points" ? coarse->points_blob : coarse->triangles_blob);
          });
    }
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
      std::sort(files.begin(), files.end(),
                [](const json& a, const json& b) { return a["name"] < b["name"]; });
      send_json(res, {{"path", rel}, {"dirs", dirs}, {"files", files}});
    });
    http.Post("/api/open", [this](const httplib::Request& req, httplib::Response& res) {
      guarded(res, [&] {
        const std::string rel = req.get_param_value("path");
        const auto file = resolve_under_root(options.browse_root, rel);
        if (!file || !fs::is_regular_file(*file) || !viewable_extension(*file)) {
          return send_error(res, 404, "no such viewable file under the root");
        }
        const std::size_t id = layers->add(*file, rel);
        // Read it now, while the path is the one just checked: loading on first use let a file
        // swapped for a symlink afterwards be read from outside the root.
        layers->get(id);
        send_json(res, {{"id", id}});
      });
    });
  }

  void event_routes() {
    get("/api/events", [this](const httplib::Request& req, httplib::Response& res) {
      // The monitor's run, or with the editor one of its runs (?run=ID; none: the latest).
      auto log = events ? events : editor->events(req.get_param_value("run"));
      if (!log) return send_error(res, 404, "no such run");
      auto slot = stream_slots->try_acquire();
      if (!slot) {
        res.set_header("Retry-After", "5");
        return send_error(res, 503,
                          "too many open event streams (" +
                              std::to_string(options.max_event_streams) +
                              "): close a monitor page and reload");
      }
      res.set_header("Cache-Control", "no-store");
      auto next = std::make_shared<std::size_t>(0);
      res.set_chunked_content_provider(
          "text/event-stream", [log, next, slot](std::size_t, httplib::DataSink& sink) {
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
    auto body = std::make_shared<const std::string>(read_whole_file(*file));
    send_bytes(req, res, body, body->data(), body->size(), std::string(content_type_for(*file)),
               "no-cache");
  }
};

ViewerServer::ViewerServer(ServerOptions options, std::shared_ptr<LayerStore> layers,
                           std::shared_ptr<EventLog> events)
    : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
  impl_->layers = std::move(layers);
  impl_->events = std::move(events);
}

ViewerServer::~ViewerServer() {
  stop();
}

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
  if (s.options.editor && s.options.browse_root.empty()) {
    throw InvalidArgument("editor", "needs a workspace root (browse_root)");
  }
  if (s.options.editor) s.token = detail::random_token();
  if (!is_color_mode(s.options.color_mode)) {
    throw InvalidArgument("color_mode", "'" + s.options.color_mode +
                                            "': give rgb, height, normal, solid or field:NAME");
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
  // httplib listens with a backlog of 5: a burst of connections (a page opening its streams,
  // or a crowd of clients) then has SYNs dropped and retried a second later. Linux takes a
  // second listen() on a listening socket as a new backlog.
  if (s.listening_socket != INVALID_SOCKET) ::listen(s.listening_socket, SOMAXCONN);
  s.name_the_server();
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
  return "http://" + (v6 ? "[" + host + "]" : host) + ":" + std::to_string(impl_->port) + "/" +
         (impl_->token.empty() ? "" : "?token=" + impl_->token);
}

std::string ViewerServer::token() const {
  return impl_->token;
}

// The bundle's folder relative to the installed executable's (src/viewer/CMakeLists.txt).
#ifndef CLOUDFORGE_WEB_INSTALL_DIR
#define CLOUDFORGE_WEB_INSTALL_DIR "../share/cloudforge/web"
#endif

fs::path find_web_dir() {
  std::vector<fs::path> tried;
  if (const char* env = std::getenv("CLOUDFORGE_WEB_DIR"); env && *env) tried.emplace_back(env);
  // An installed binary's own bundle first (PREFIX/bin -> PREFIX/share/cloudforge/web), so that
  // it never serves the build folder's, which may be newer or gone; a build-tree binary has
  // nothing there and falls through to its build folder.
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) tried.push_back((exe.parent_path() / CLOUDFORGE_WEB_INSTALL_DIR).lexically_normal());
#ifdef CLOUDFORGE_WEB_BUILD_DIR
  tried.emplace_back(CLOUDFORGE_WEB_BUILD_DIR);
#endif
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

bool is_color_mode(std::string_view mode) {
  if (mode.empty() || mode == "auto") return true;
  for (std::string_view builtin : kBuiltInColorModes) {
    if (mode == builtin) return true;
  }
  return mode.starts_with("field:") && mode.size() > 6;
}

}  // namespace cloudforge::viewer
