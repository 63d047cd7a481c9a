#pragma once
// JSON bodies for the server's routes (internal to viewer/).
#include <string>

#include <httplib.h>
#include <nlohmann/json.hpp>

namespace cloudforge::viewer::detail {

inline void send_json(httplib::Response& res, const nlohmann::json& body, int status = 200) {
  res.status = status;
  res.set_header("Cache-Control", "no-store");
  // Replaced, not thrown: a file name on disk need not be UTF-8.
  res.set_content(body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace),
                  "application/json");
}

inline void send_error(httplib::Response& res, int status, const std::string& message) {
  send_json(res, {{"error", message}}, status);
}

}  // namespace cloudforge::viewer::detail
