// libFuzzer entry for the viewer's HTTP server: the input is sent verbatim as the raw bytes of
// one connection to a live server (loopback) that holds a cloud, a mesh, an LOD cloud, a browse
// root and a finished run's events. Whatever arrives, the server must answer or close, never
// crash, read past a buffer or leak; a response must never carry more bytes than it claims.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>

#include "cloudforge/pipeline/events.hpp"
#include "cloudforge/viewer/server.hpp"

namespace {

namespace fs = std::filesystem;
using namespace cloudforge::viewer;

struct LiveServer {
  fs::path dir;
  std::unique_ptr<ViewerServer> server;
  int port = 0;
};

LiveServer& live_server() {
  static LiveServer* live = [] {
    auto* s = new LiveServer;
    char pattern[] = "/tmp/cloudforge-fuzz-http-XXXXXX";
    s->dir = ::mkdtemp(pattern);
    fs::create_directories(s->dir / "web");
    fs::create_directories(s->dir / "root" / "sub");
    std::ofstream(s->dir / "web" / "index.html") << "<!doctype html><title>fuzz</title>";
    std::ofstream(s->dir / "web" / "app.js") << "console.log(1)";
    std::ofstream(s->dir / "root" / "tri.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    std::ofstream cloud(s->dir / "root" / "sub" / "scan.xyz");
    for (int i = 0; i < 1500; ++i) cloud << i % 37 << ' ' << i % 11 << ' ' << i % 5 << '\n';
    cloud.close();
    auto layers = std::make_shared<LayerStore>(1000);  // the 1500-point cloud is streamed by LOD
    layers->get(layers->add(s->dir / "root" / "tri.obj"));
    layers->get(layers->add(s->dir / "root" / "sub" / "scan.xyz"));
    auto events = std::make_shared<EventLog>();
    events->append(
        cloudforge::pipeline::events::pipeline_started("p.json", "", nlohmann::json::array()));
    events->close();
    ServerOptions options;
    options.web_dir = s->dir / "web";
    options.browse_root = s->dir / "root";
    options.mode = "serve";
    options.editor = true;  // validate, open and save are fuzzed too (runs are refused below)
    // One request per connection, and a short wait for the rest of an incomplete one: every
    // input ends with the server closing (httplib answers nothing on a half-closed connection,
    // and ignores a pipelined second request until its idle timeout).
    options.max_requests_per_connection = 1;
    options.idle_timeout = std::chrono::milliseconds(100);
    s->server = std::make_unique<ViewerServer>(options, layers, events);
    s->port = s->server->start();
    return s;
  }();
  return *live;
}

bool send_all(int fd, const std::uint8_t* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::send(fd, data, size, MSG_NOSIGNAL);
    if (n <= 0) return false;
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

// No response may claim more bytes than this server holds (the range bug answered
// `bytes=999999999-` with a Content-Length near 2^64); reads past a body are ASan's to catch.
void check_lengths(const std::string& response) {
  constexpr std::string_view kField = "\r\nContent-Length: ";
  for (std::size_t at = 0; (at = response.find(kField, at)) != std::string::npos; ++at) {
    const unsigned long long length =
        std::strtoull(response.c_str() + at + kField.size(), nullptr, 10);
    if (length > (1ull << 26)) {
      std::fprintf(stderr, "fuzz_http: Content-Length %llu from a server holding a few KB\n",
                   length);
      std::abort();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  LiveServer& s = live_server();
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(s.port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    std::fprintf(stderr, "fuzz_http: the server stopped accepting connections\n");
    std::abort();
  }
  // A save carries the real token where the input says @TOKEN@, so the fuzzer gets past the
  // check into the body and path handling; runs never do (a valid heavy pipeline is no bug).
  std::string request(reinterpret_cast<const char*>(data), size);
  if (request.rfind("POST /api/pipeline", 0) == 0) {
    for (std::size_t at; (at = request.find("@TOKEN@")) != std::string::npos;) {
      request.replace(at, 7, s.server->token());
    }
  }
  send_all(fd, reinterpret_cast<const std::uint8_t*>(request.data()), request.size());
  // Ends most header blocks that the mutations left open, so the server answers at once
  // instead of waiting out its idle timeout (a body it still expects does wait).
  static constexpr std::uint8_t kEnd[] = {'\r', '\n', '\r', '\n'};
  send_all(fd, kEnd, sizeof kEnd);
  std::string response;
  char buffer[65536];
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 5000) <= 0) break;
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n <= 0) break;
    response.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  check_lengths(response);
  return 0;
}
