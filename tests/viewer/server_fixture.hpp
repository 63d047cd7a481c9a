#pragma once
// What the server tests share: a server over a temporary web folder and results root, an httplib
// client, and raw sockets for requests no client library would send.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "cloudforge/viewer/server.hpp"
#include "support/test_support.hpp"
// After Eigen: the OpenSSL headers httplib pulls in define macros that break Eigen's.
#include <httplib.h>
#include "cloudforge/core/error.hpp"

namespace cloudforge::viewer {

namespace fs = std::filesystem;

// A connected loopback socket, or -1.
int connect_loopback(int port);
// Writes all of `bytes`; false when the peer is gone.
bool send_all(int fd, const std::string& bytes);
// Reads until the peer closes (or `timeout_s` of silence); returns what came.
std::string read_until_closed(int fd, int timeout_s = 30);
// The full response to `request_bytes` sent verbatim on a fresh connection, "" if none.
std::string raw_exchange(int port, const std::string& request_bytes);
// The full response to a GET sent verbatim (Host: 127.0.0.1:PORT unless `host` is given), with
// `extra_headers` ("Name: value\r\n" lines) added.
std::string raw_get(int port, const std::string& target, std::string host = {},
                    const std::string& extra_headers = {});

// A raw response split into status, headers (names lower-cased) and body.
struct RawResponse {
  int status = 0;
  std::map<std::string, std::string> headers;
  std::string body;
  std::string header(const std::string& lower_name) const;
};
RawResponse parse_raw_response(const std::string& text);

struct ServerFixture : ::testing::Test {
  test::TempDir dir;
  fs::path web = dir.path() / "web";
  fs::path root = dir.path() / "results";
  PointCloud cloud = test::random_cloud(3000, 9);
  std::shared_ptr<LayerStore> layers = std::make_shared<LayerStore>(1000);  // LOD above 1000
  std::unique_ptr<ViewerServer> server;
  std::unique_ptr<httplib::Client> client;

  void SetUp() override;
  // Starts the server on any free port with `options` (web_dir is the fixture's).
  void start(ServerOptions options, std::shared_ptr<EventLog> events = nullptr);
  // `cloudforge serve --root`: browsing and opening files under the fixture's root.
  void start_serving_root();
  int port() const;
};

}  // namespace cloudforge::viewer
