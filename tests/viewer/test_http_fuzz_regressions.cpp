// Replays every raw request kept in tests/fixtures/fuzz_regressions/http/ (the HTTP fuzz
// target's findings, and the hostile review's) against a server laid out as fuzz/fuzz_http.cpp
// lays it out: each must get a complete answer or a close, never a crash, a hang or a body
// longer than it claims, and the server must answer a normal request afterwards.
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "viewer/server_fixture.hpp"

namespace cloudforge::viewer {
namespace {

TEST_F(ServerFixture, FuzzRegressionInputsGetAnAnswerAndLeaveTheServerWorking) {
  std::ofstream(root / "tri.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  layers->add(root / "tri.obj");                   // 0: a mesh (12-byte triangles blob)
  layers->add(root / "sub" / "scan.pcd");          // 1: an LOD cloud (empty triangles blob)
  std::ofstream(root / "extra.xyz") << "1 2 3\n";  // what a smuggled request would open
  ServerOptions options;  // as fuzz/fuzz_http.cpp: one request per connection
  options.browse_root = root;
  options.max_requests_per_connection = 1;
  options.idle_timeout = std::chrono::milliseconds(100);
  start(options);
  const fs::path kept = fs::path(CLOUDFORGE_FIXTURES_DIR) / "fuzz_regressions" / "http";
  ASSERT_TRUE(fs::is_directory(kept));
  int replayed = 0;
  for (const auto& entry : fs::directory_iterator(kept)) {
    SCOPED_TRACE(entry.path().filename().string());
    // The fixtures name the host without a port, as the fuzzer's seeds do.
    const std::string bytes = test::read_bytes(entry.path().string());
    const int fd = connect_loopback(port());
    ASSERT_GE(fd, 0);
    send_all(fd, bytes + "\r\n\r\n");  // as the fuzzer ends every input
    const std::string response = read_until_closed(fd, 20);
    ::close(fd);
    const RawResponse r = parse_raw_response(response);
    EXPECT_NE(r.status, 0) << "no complete answer:\n" << response;
    // A complete answer: its length declared and met (the spinning empty blob declared none).
    ASSERT_FALSE(r.header("content-length").empty()) << response.substr(0, 300);
    EXPECT_EQ(std::to_string(r.body.size()), r.header("content-length")) << response.substr(0, 300);
    EXPECT_EQ(layers->list().size(), 2u) << "a refused request opened a file";
    auto config = client->Get("/api/config");
    ASSERT_TRUE(config) << "the server stopped answering";
    EXPECT_EQ(config->status, 200);
    ++replayed;
  }
  EXPECT_GE(replayed, 4);
}

}  // namespace
}  // namespace cloudforge::viewer
