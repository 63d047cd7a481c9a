// Raw-socket helpers and the server fixture shared by the server tests.
#include "viewer/server_fixture.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <fstream>

#include "cloudforge/io/io.hpp"

namespace cloudforge::viewer {

int connect_loopback(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

bool send_all(int fd, const std::string& bytes) {
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return false;
    sent += static_cast<std::size_t>(n);
  }
  return true;
}

std::string read_until_closed(int fd, int timeout_s) {
  std::string response;
  char buffer[4096];
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, timeout_s * 1000) <= 0) break;
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n <= 0) break;
    response.append(buffer, static_cast<std::size_t>(n));
  }
  return response;
}

std::string raw_exchange(int port, const std::string& request_bytes) {
  const int fd = connect_loopback(port);
  if (fd < 0) return "";
  send_all(fd, request_bytes);
  std::string response = read_until_closed(fd);
  ::close(fd);
  return response;
}

std::string raw_get(int port, const std::string& target, std::string host,
                    const std::string& extra_headers) {
  if (host.empty()) host = "127.0.0.1:" + std::to_string(port);
  return raw_exchange(port, "GET " + target + " HTTP/1.1\r\nHost: " + host + "\r\n" +
                                extra_headers + "Connection: close\r\n\r\n");
}

std::string RawResponse::header(const std::string& lower_name) const {
  auto it = headers.find(lower_name);
  return it == headers.end() ? "" : it->second;
}

RawResponse parse_raw_response(const std::string& text) {
  RawResponse r;
  const std::size_t end = text.find("\r\n\r\n");
  if (end == std::string::npos || text.rfind("HTTP/1.1 ", 0) != 0) return r;
  r.status = std::stoi(text.substr(9, 3));
  std::size_t line = text.find("\r\n") + 2;
  while (line < end) {
    const std::size_t next = text.find("\r\n", line);
    const std::string h = text.substr(line, next - line);
    const std::size_t colon = h.find(':');
    std::string name = h.substr(0, colon);
    std::transform(name.begin(), name.end(), name.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    std::size_t value = colon + 1;
    while (value < h.size() && h[value] == ' ') ++value;
    r.headers[name] = h.substr(value);
    line = next + 2;
  }
  r.body = text.substr(end + 4);
  return r;
}

void ServerFixture::SetUp() {
  fs::create_directories(web);
  fs::create_directories(root / "sub");
  std::ofstream(web / "index.html") << "<!doctype html><title>cloudforge</title>";
  std::ofstream(web / "app.js") << "console.log(1)";
  std::ofstream(dir.path() / "secret.txt") << "TOP-SECRET";
  fs::create_symlink(dir.path() / "secret.txt", web / "leak.js");
  fs::create_symlink(dir.path(), root / "outside");
  cloud.extra.clear();
  write_point_cloud((root / "sub" / "scan.pcd").string(), cloud);
  std::ofstream(root / "notes.md") << "not a cloud";
}

void ServerFixture::start(ServerOptions options, std::shared_ptr<EventLog> events) {
  options.web_dir = web;
  server = std::make_unique<ViewerServer>(options, layers, events);
  const int port = server->start();
  client = std::make_unique<httplib::Client>("127.0.0.1", port);
  client->set_read_timeout(10, 0);
}

void ServerFixture::start_serving_root() {
  ServerOptions options;
  options.browse_root = root;
  options.mode = "serve";
  start(options);
}

int ServerFixture::port() const {
  return std::stoi(server->url().substr(server->url().rfind(':') + 1));
}

}  // namespace cloudforge::viewer
