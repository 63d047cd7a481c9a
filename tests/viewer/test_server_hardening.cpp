// The server against hostile clients, over raw sockets: byte ranges on every binary endpoint
// (never a byte past the body, 416 past its end), one Host header, bounded request bodies,
// cross-origin POSTs, event streams that cannot starve other requests, many clients at once.
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <thread>

#include "cloudforge/pipeline/events.hpp"
#include "viewer/server_fixture.hpp"

namespace cloudforge::viewer {
namespace {

using nlohmann::json;

struct HardeningFixture : ServerFixture {
  std::string get_whole(const std::string& target) {
    const RawResponse r = parse_raw_response(raw_get(port(), target));
    EXPECT_EQ(r.status, 200) << target;
    return r.body;
  }
  RawResponse get_range(const std::string& target, const std::string& range) {
    return parse_raw_response(raw_get(port(), target, {}, "Range: " + range + "\r\n"));
  }
};

// Every binary endpoint: a small cloud, a mesh's triangles, an LOD node, a static file.
std::vector<std::string> binary_targets(LayerStore& layers, const fs::path& root) {
  std::ofstream(root / "tri.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const std::size_t mesh = layers.add(root / "tri.obj");
  const std::size_t big = layers.add(root / "sub" / "scan.pcd");  // 3000 points: LOD
  return {"/api/layers/" + std::to_string(mesh) + "/points.bin",
          "/api/layers/" + std::to_string(mesh) + "/triangles.bin",
          "/api/layers/" + std::to_string(big) + "/lod/0.bin",
          "/api/layers/" + std::to_string(big) + "/lod/1.bin",
          "/app.js",
          "/"};
}

TEST_F(HardeningFixture, RangesAreClampedToTheBodyOnEveryBinaryEndpoint) {
  const auto targets = binary_targets(*layers, root);
  start({});
  for (const std::string& target : targets) {
    const std::string whole = get_whole(target);
    ASSERT_GE(whole.size(), 12u) << target;
    const std::string n = std::to_string(whole.size());

    // Past the end: clamped, never a byte of server memory beyond the body.
    RawResponse r = get_range(target, "bytes=0-65535");
    EXPECT_EQ(r.status, 206) << target;
    EXPECT_EQ(r.body, whole) << target;
    EXPECT_EQ(r.header("content-length"), n) << target;
    EXPECT_EQ(r.header("content-range"), "bytes 0-" + std::to_string(whole.size() - 1) + "/" + n);

    r = get_range(target, "bytes=2-5");
    EXPECT_EQ(r.status, 206) << target;
    EXPECT_EQ(r.body, whole.substr(2, 4)) << target;
    EXPECT_EQ(r.header("content-range"), "bytes 2-5/" + n) << target;

    r = get_range(target, "bytes=-3");
    EXPECT_EQ(r.status, 206) << target;
    EXPECT_EQ(r.body, whole.substr(whole.size() - 3)) << target;

    r = get_range(target, "bytes=" + std::to_string(whole.size() - 1) + "-");
    EXPECT_EQ(r.status, 206) << target;
    EXPECT_EQ(r.body, whole.substr(whole.size() - 1)) << target;

    for (const std::string& bad :
         std::vector<std::string>{"bytes=999999999-", "bytes=" + n + "-",
                                  "bytes=99999999999999999999999-", "bytes=-0"}) {
      r = get_range(target, bad);
      EXPECT_EQ(r.status, 416) << target << " " << bad;
      // cpp-httplib refuses a number too large for it itself, without Content-Range.
      if (bad.size() < 20) {
        EXPECT_EQ(r.header("content-range"), "bytes */" + n) << target << " " << bad;
      }
      EXPECT_EQ(std::to_string(r.body.size()), r.header("content-length")) << target << " " << bad;
    }

    // Several ranges: refused by sending the whole body, as a server may.
    r = get_range(target, "bytes=0-1,4-5");
    EXPECT_EQ(r.status, 200) << target;
    EXPECT_EQ(r.body, whole) << target;
  }
}

// httplib took a zero-length provider for one of unknown length and called it forever: no
// Content-Length, the connection never closed, a core spinning per request.
TEST_F(HardeningFixture, EmptyBodiesAreAnsweredAndClosed) {
  const std::size_t cloud_layer = layers->add(root / "sub" / "scan.pcd");
  start({});
  const std::string target = "/api/layers/" + std::to_string(cloud_layer) + "/triangles.bin";
  RawResponse r = parse_raw_response(raw_get(port(), target));
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.header("content-length"), "0");
  EXPECT_EQ(r.body, "");
  r = parse_raw_response(raw_get(port(), target, {}, "Range: bytes=0-10\r\n"));
  EXPECT_EQ(r.status, 416);  // no byte of an empty body can be served
  EXPECT_EQ(r.header("content-range"), "bytes */0");
}

TEST_F(HardeningFixture, JsonAnswersIgnoreRanges) {
  start({});
  const RawResponse r = get_range("/api/config", "bytes=0-3");
  EXPECT_EQ(r.status, 200);
  EXPECT_TRUE(json::accept(r.body)) << r.body;
  const RawResponse missing = get_range("/api/layers/5/points.bin", "bytes=999999999-");
  EXPECT_EQ(missing.status, 404);
  EXPECT_TRUE(json::accept(missing.body)) << missing.body;
}

TEST_F(HardeningFixture, ARequestNeedsExactlyOneHostHeader) {
  start({});
  const std::string p = std::to_string(port());
  const RawResponse two = parse_raw_response(
      raw_exchange(port(), "GET /app.js HTTP/1.1\r\nHost: 127.0.0.1:" + p +
                               "\r\nHost: evil.example\r\nConnection: close\r\n\r\n"));
  EXPECT_EQ(two.status, 400);
  const RawResponse none =
      parse_raw_response(raw_exchange(port(), "GET /app.js HTTP/1.1\r\nConnection: close\r\n\r\n"));
  EXPECT_EQ(none.status, 400);
}

TEST_F(HardeningFixture, LargeRequestBodiesAreRefusedUnread) {
  start_serving_root();
  const std::string head =
      "POST /api/open?path=sub/scan.pcd HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port()) +
      "\r\n";
  // Claims 400 MB: answered 413 from the headers alone, the body never read.
  RawResponse r =
      parse_raw_response(raw_exchange(port(), head + "Content-Length: 400000000\r\n\r\n"));
  EXPECT_EQ(r.status, 413);
  EXPECT_EQ(r.header("connection"), "close");
  r = parse_raw_response(
      raw_exchange(port(), head + "Content-Length: 99999999999999999999999\r\n\r\n"));
  EXPECT_EQ(r.status, 413);
  // A chunked body is refused before it is read: its length is not known up front.
  r = parse_raw_response(raw_exchange(port(), head + "Transfer-Encoding: chunked\r\n\r\n"));
  EXPECT_EQ(r.status, 411);
  // A small body is fine.
  r = parse_raw_response(
      raw_exchange(port(), head + "Content-Length: 2\r\nConnection: close\r\n\r\n{}"));
  EXPECT_EQ(r.status, 200) << r.body;
}

// A refused request ends its connection: its unread body (here a second request, which the
// Origin check would not have stopped on its own) is never taken for a request.
TEST_F(HardeningFixture, NothingAfterARefusalIsServed) {
  start_serving_root();
  const std::string host = "Host: 127.0.0.1:" + std::to_string(port()) + "\r\n";
  const std::string smuggled =
      "POST /api/open?path=sub/scan.pcd HTTP/1.1\r\n" + host + "Content-Length: 0\r\n\r\n";
  const std::vector<std::string> refused_heads = {
      "POST /api/open?path=x HTTP/1.1\r\n" + host + "Origin: http://evil.example\r\n",
      "POST /api/open?path=x HTTP/1.1\r\nHost: evil.example\r\n",
      "POST /api/open?path=x HTTP/1.1\r\n" + host + host,
      "POST /api/open?path=x HTTP/1.1\r\n" + host + "Content-Length: +7\r\n",
  };
  for (const std::string& head : refused_heads) {
    const std::string length = head.find("Content-Length") == std::string::npos
                                   ? "Content-Length: " + std::to_string(smuggled.size()) + "\r\n"
                                   : "";
    const std::string response = raw_exchange(port(), head + length + "\r\n" + smuggled);
    const RawResponse r = parse_raw_response(response);
    EXPECT_GE(r.status, 400) << head;
    EXPECT_EQ(r.header("connection"), "close") << head;
    EXPECT_EQ(r.header("keep-alive"), "") << head;
    EXPECT_EQ(response.find("HTTP/1.1", 1), std::string::npos) << head << "\n" << response;
  }
  EXPECT_EQ(layers->list().size(), 0u);
}

TEST_F(HardeningFixture, ContentLengthIsOnePlainNumber) {
  start_serving_root();
  const std::string head =
      "POST /api/open?path=sub/scan.pcd HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port()) +
      "\r\n";
  for (const std::string value : {"+70000000", "-1", "0x10", "12abc"}) {
    const RawResponse r =
        parse_raw_response(raw_exchange(port(), head + "Content-Length: " + value + "\r\n\r\n"));
    EXPECT_EQ(r.status, 400) << "'" << value << "'";
  }
  const RawResponse two = parse_raw_response(
      raw_exchange(port(), head + "Content-Length: 0\r\nContent-Length: 0\r\n\r\n"));
  EXPECT_EQ(two.status, 400);
}

TEST_F(HardeningFixture, CrossOriginPostsAreRefused) {
  start_serving_root();
  const std::string p = std::to_string(port());
  auto post = [&](const std::string& origin) {
    return parse_raw_response(
        raw_exchange(port(), "POST /api/open?path=sub/scan.pcd HTTP/1.1\r\nHost: 127.0.0.1:" + p +
                                 "\r\nOrigin: " + origin +
                                 "\r\nContent-Length: 0\r\nConnection: close\r\n\r\n"));
  };
  EXPECT_EQ(post("http://evil.example").status, 403);
  EXPECT_EQ(post("null").status, 403);
  EXPECT_EQ(post("http://127.0.0.1:" + std::to_string(port() + 1)).status, 403);
  EXPECT_EQ(post("http://127.0.0.1").status, 403);  // port 80 is another origin
  EXPECT_EQ(post("http://localhost").status, 403);
  EXPECT_EQ(post("http://127.0.0.1:" + p + "\r\nOrigin: http://evil.example").status, 403);
  EXPECT_EQ(layers->list().size(), 0u);  // refused before anything was opened
  EXPECT_EQ(post("http://127.0.0.1:" + p).status, 200);
  EXPECT_EQ(post("http://localhost:" + p).status, 200);
  EXPECT_FALSE(layers->list().empty());
}

// Open event streams and idle half-sent requests must not keep anyone else out. The idle timeout
// is a minute here, so a worker held by an idle connection stays held for the whole test.
TEST_F(HardeningFixture, StreamsAndIdleClientsDoNotStarveOtherRequests) {
  auto events = std::make_shared<EventLog>();  // left open: streams stay open
  events->append(pipeline::events::pipeline_started("p.json", "", json::array()));
  ServerOptions options;
  options.max_event_streams = 40;
  options.idle_timeout = std::chrono::seconds(60);
  start(options, events);
  const std::string request =
      "GET /api/events HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port()) + "\r\n\r\n";
  std::vector<int> streams, idle;
  for (int i = 0; i < 40; ++i) {
    const int fd = connect_loopback(port());
    ASSERT_GE(fd, 0);
    ASSERT_TRUE(send_all(fd, request));
    char first[64];
    ASSERT_GT(::read(fd, first, sizeof first), 0) << "stream " << i << " got no answer";
    EXPECT_EQ(std::string(first, 12), "HTTP/1.1 200") << "stream " << i;
    streams.push_back(fd);
  }
  // Past the limit: 503 at once, not a hang.
  const RawResponse refused = parse_raw_response(
      raw_exchange(port(), request.substr(0, request.size() - 2) + "Connection: close\r\n\r\n"));
  EXPECT_EQ(refused.status, 503);
  for (int i = 0; i < 40; ++i) {
    const int fd = connect_loopback(port());
    ASSERT_GE(fd, 0);
    ASSERT_TRUE(send_all(fd, "GET /api/layers HTTP/1.1\r\nHo"));
    idle.push_back(fd);
  }
  client->set_read_timeout(20, 0);
  auto answered = client->Get("/api/layers");
  ASSERT_TRUE(answered) << "/api/layers got no answer with 40 streams and 40 idle clients open";
  EXPECT_EQ(answered->status, 200);
  for (int fd : idle) ::close(fd);
  for (int fd : streams) ::close(fd);
  // A closed stream gives its slot back (noticed at its next keep-alive write).
  bool reopened = false;
  for (int attempt = 0; attempt < 100 && !reopened; ++attempt) {
    const int fd = connect_loopback(port());
    send_all(fd, request);
    char first[64];
    reopened = ::read(fd, first, sizeof first) >= 12 && std::string(first, 12) == "HTTP/1.1 200";
    ::close(fd);
    if (!reopened) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_TRUE(reopened);
}

TEST_F(HardeningFixture, ManyClientsAtOnceAllGetTheirBytes) {
  const auto targets = binary_targets(*layers, root);
  start({});
  std::vector<std::string> expected;
  for (const std::string& t : targets) expected.push_back(get_whole(t));
  std::atomic<int> wrong{0};
  std::vector<std::thread> clients;
  for (int c = 0; c < 48; ++c) {
    clients.emplace_back([&, c] {
      httplib::Client http("127.0.0.1", port());
      http.set_read_timeout(30, 0);
      http.set_keep_alive(true);
      for (int i = 0; i < 10; ++i) {
        const std::size_t t = static_cast<std::size_t>(c + i) % targets.size();
        auto res = http.Get(targets[t]);
        if (!res || res->status != 200 || res->body != expected[t]) ++wrong;
      }
    });
  }
  for (auto& t : clients) t.join();
  EXPECT_EQ(wrong, 0);
}

}  // namespace
}  // namespace cloudforge::viewer
