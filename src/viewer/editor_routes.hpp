#pragma once
// The pipeline editor's API under `serve --root`: stage declarations, validation, pipelines
// opened and saved in the workspace, runs in the server process (internal to viewer/).
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "cloudforge/viewer/event_log.hpp"
#include "cloudforge/viewer/layer_store.hpp"
#include "editor_runs.hpp"

// Declared only: httplib's OpenSSL headers must come after Eigen's (server_fixture.hpp).
namespace httplib {
class Server;
struct Request;
struct Response;
}  // namespace httplib

namespace cloudforge::viewer::detail {

// Runs a handler's body, turning exceptions into JSON errors (the server's guarded()).
using Guard = std::function<void(httplib::Response&, const std::function<void()>&)>;

class EditorRoutes {
 public:
  EditorRoutes(std::filesystem::path root, std::shared_ptr<LayerStore> layers, std::string token);
  void add_to(httplib::Server& http, Guard guard);
  // The events of run `id` ("" = the latest), or nullptr.
  std::shared_ptr<EventLog> events(const std::string& id) { return runs_.events(id); }

 private:
  std::filesystem::path root_;
  std::string token_;
  EditorRuns runs_;
  Guard guard_;

  // A POST that changes state: refused (403) without this server's token.
  void post_with_token(httplib::Server& http, const std::string& pattern,
                       std::function<void(const httplib::Request&, httplib::Response&)> handler);
  void save(const httplib::Request& req, httplib::Response& res);
  void run(const httplib::Request& req, httplib::Response& res);
};

// 128 random bits from std::random_device (the kernel's generator), as 32 hex digits.
std::string random_token();
// Compares in time that depends only on the lengths, so a wrong guess says nothing of how close.
bool same_token(std::string_view given, std::string_view expected);

}  // namespace cloudforge::viewer::detail
