// Routes of the pipeline editor: every state change needs the server's token.
#include "editor_routes.hpp"

#include <random>

#include "cloudforge/core/error.hpp"
#include "cloudforge/pipeline/registry.hpp"
#include "cloudforge/viewer/workspace_pipeline.hpp"
#include "editor_files.hpp"
#include "http_json.hpp"

namespace cloudforge::viewer::detail {

namespace fs = std::filesystem;
using nlohmann::json;

std::string random_token() {
  std::random_device device;  // /dev/urandom (getrandom) on Linux
  static constexpr char kHex[] = "0123456789abcdef";
  std::string token;
  for (int word = 0; word < 4; ++word) {
    std::uint32_t bits = device();
    for (int i = 0; i < 8; ++i, bits >>= 4) token += kHex[bits & 0xF];
  }
  return token;
}

bool same_token(std::string_view given, std::string_view expected) {
  if (given.size() != expected.size() || expected.empty()) return false;
  unsigned char differ = 0;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    differ |= static_cast<unsigned char>(given[i] ^ expected[i]);
  }
  return differ == 0;
}

EditorRoutes::EditorRoutes(fs::path root, std::shared_ptr<LayerStore> layers, std::string token)
    : root_(fs::canonical(root)), token_(std::move(token)), runs_(root_, std::move(layers)) {}

void EditorRoutes::post_with_token(
    httplib::Server& http, const std::string& pattern,
    std::function<void(const httplib::Request&, httplib::Response&)> handler) {
  http.Post(pattern, [this, handler = std::move(handler)](const httplib::Request& req,
                                                          httplib::Response& res) {
    if (req.get_header_value_count("X-Cloudforge-Token") != 1 ||
        !same_token(req.get_header_value("X-Cloudforge-Token"), token_)) {
      return send_error(res, 403,
                        "missing or wrong X-Cloudforge-Token header: open the editor from the "
                        "URL `cloudforge serve` printed (it carries ?token=)");
    }
    guard_(res, [&] { handler(req, res); });
  });
}

void EditorRoutes::add_to(httplib::Server& http, Guard guard) {
  guard_ = std::move(guard);
  auto get = [this, &http](const std::string& pattern, httplib::Server::Handler handler) {
    http.Get(pattern, [this, handler = std::move(handler)](const httplib::Request& req,
                                                           httplib::Response& res) {
      guard_(res, [&] { handler(req, res); });
    });
  };
  get("/api/stages", [](const httplib::Request&, httplib::Response& res) {
    json all = json::array();
    for (const auto* s : pipeline::StageRegistry::builtin().all()) all.push_back(s->to_json());
    send_json(res, all);
  });
  // Validation changes nothing, so it needs no token (and the page checks every edit).
  http.Post("/api/validate", [this](const httplib::Request& req, httplib::Response& res) {
    guard_(res, [&] {
      const std::string source = req.has_param("path") ? req.get_param_value("path") : "pipeline";
      send_json(res, check_in_workspace(req.body, source, root_).report);
    });
  });
  get("/api/pipelines", [this](const httplib::Request&, httplib::Response& res) {
    send_json(res, {{"pipelines", list_pipelines(root_)}});
  });
  get("/api/pipeline", [this](const httplib::Request& req, httplib::Response& res) {
    const std::string rel = req.get_param_value("path");
    const std::string text = read_pipeline(root_, rel);
    const json parsed = json::parse(text, nullptr, false);
    if (parsed.is_discarded()) return send_error(res, 422, "'" + rel + "' is not JSON");
    send_json(res, {{"path", rel},
                    {"pipeline", parsed},
                    {"check", check_in_workspace(text, rel, root_).report}});
  });
  get("/api/runs", [this](const httplib::Request&, httplib::Response& res) {
    send_json(res, {{"runs", runs_.list()}});
  });
  post_with_token(http, "/api/pipeline",
                  [this](const httplib::Request& req, httplib::Response& res) { save(req, res); });
  post_with_token(http, "/api/run",
                  [this](const httplib::Request& req, httplib::Response& res) { run(req, res); });
}

namespace {

// True when `value` nests deeper than `limit` arrays and objects (looks no deeper than that).
bool nested_deeper_than(const nlohmann::ordered_json& value, int limit) {
  if (!value.is_structured()) return false;
  if (limit == 0) return true;
  for (const auto& child : value) {
    if (nested_deeper_than(child, limit - 1)) return true;
  }
  return false;
}

}  // namespace

void EditorRoutes::save(const httplib::Request& req, httplib::Response& res) {
  const std::string rel = req.get_param_value("path");
  // In the page's key order (type, tag, inputs, parameters), as a person would write it.
  const nlohmann::ordered_json parsed = nlohmann::ordered_json::parse(req.body, nullptr, false);
  if (parsed.is_discarded()) return send_error(res, 400, "the body is not JSON");
  // Indented, n nested brackets take n^2 bytes: 64 KiB of them would be a 2 GB file.
  if (nested_deeper_than(parsed, 64)) {
    return send_error(res, 400, "the body nests deeper than 64 levels: no pipeline does");
  }
  try {
    save_pipeline(root_, rel, parsed.dump(2) + "\n");
  } catch (const InvalidArgument& e) {
    return send_error(res, 403, std::string("refused: ") + e.what());
  }
  send_json(res, {{"path", rel}, {"check", check_in_workspace(req.body, rel, root_).report}});
}

void EditorRoutes::run(const httplib::Request& req, httplib::Response& res) {
  const json body = json::parse(req.body, nullptr, false);
  if (!body.is_object() || !body.value("path", json()).is_string()) {
    return send_error(res, 400,
                      "expected {\"path\": \"PIPELINE.json\"} (and optionally \"pipeline\")");
  }
  const std::string rel = body["path"];
  const std::string text =
      body.contains("pipeline") ? body["pipeline"].dump() : read_pipeline(root_, rel);
  const auto reserved = runs_.reserve();
  if (!reserved) return send_error(res, 409, "a run is in progress: wait for it to finish");
  const auto& [id, dir] = *reserved;
  // Named by its place in the workspace, so the file checks compare it with the run's own files.
  WorkspaceCheck checked =
      check_in_workspace(text, (root_ / rel).string(), root_,
                         {{"the run's event log", (dir / "events.jsonl").string()}});
  if (!checked.pipeline) {
    runs_.release(id);
    return send_json(res, {{"error", "the pipeline is not valid"}, {"check", checked.report}}, 422);
  }
  runs_.start(std::move(*checked.pipeline), id, rel);
  send_json(res, {{"run", id}, {"events", "/api/events?run=" + id}}, 202);
}

}  // namespace cloudforge::viewer::detail
