// The HTTP server end to end: front end and data served with their content types, traversal
// refused on the wire (raw requests, so no client normalises the path), geometry decoding to the
// file's coordinates, LOD nodes covering the cloud, a folder listing only under --root, events.
#include <cstring>
#include <fstream>
#include <set>

#include "cloudforge/io/io.hpp"
#include "cloudforge/pipeline/events.hpp"
#include "cloudforge/viewer/geometry_encoding.hpp"
#include "viewer/server_fixture.hpp"

namespace cloudforge::viewer {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

TEST_F(ServerFixture, ServesTheFrontEndWithContentTypes) {
  start({});
  auto index = client->Get("/");
  ASSERT_TRUE(index);
  EXPECT_EQ(index->status, 200);
  EXPECT_EQ(index->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_EQ(index->get_header_value("X-Content-Type-Options"), "nosniff");
  auto js = client->Get("/app.js");
  ASSERT_TRUE(js);
  EXPECT_EQ(js->get_header_value("Content-Type"), "text/javascript; charset=utf-8");
  EXPECT_EQ(js->body, "console.log(1)");
  EXPECT_EQ(client->Get("/missing.js")->status, 404);
  EXPECT_EQ(client->Get("/api/nothing")->status, 404);
}

TEST_F(ServerFixture, RefusesTraversalOnTheWire) {
  start({});
  for (const std::string target :
       {"/../secret.txt", "/../../../../etc/passwd", "/%2e%2e/secret.txt", "/%2E%2E/secret.txt",
        "/..%2fsecret.txt", "/%2e%2e%2fsecret.txt", "/leak.js", "/./../secret.txt",
        "/..\\secret.txt", "//etc/passwd"}) {
    const std::string response = raw_get(port(), target);
    ASSERT_FALSE(response.empty()) << target;
    EXPECT_EQ(response.rfind("HTTP/1.1 200", 0), std::string::npos) << target << "\n" << response;
    EXPECT_EQ(response.find("TOP-SECRET"), std::string::npos) << target;
    EXPECT_EQ(response.find("root:"), std::string::npos) << target;
  }
  EXPECT_NE(raw_get(port(), "/app.js").rfind("HTTP/1.1 200", 0), std::string::npos);
}

TEST_F(ServerFixture, GeometryDecodesToTheFileCoordinates) {
  layers = std::make_shared<LayerStore>(100000);
  const std::size_t id = layers->add(root / "sub" / "scan.pcd");
  start({});
  auto info = client->Get("/api/layers/" + std::to_string(id) + "/info");
  ASSERT_TRUE(info);
  ASSERT_EQ(info->status, 200) << info->body;
  const json meta = json::parse(info->body);
  EXPECT_EQ(meta["points"], cloud.size());
  EXPECT_EQ(meta["kind"], "cloud");
  auto blob = client->Get("/api/layers/0/points.bin");
  ASSERT_TRUE(blob);
  EXPECT_EQ(blob->get_header_value("Content-Type"), "application/octet-stream");
  const auto* bytes = reinterpret_cast<const std::byte*>(blob->body.data());
  const auto points = decode_positions({bytes, blob->body.size()});
  const PointCloud reread = read_point_cloud((root / "sub" / "scan.pcd").string());
  ASSERT_EQ(points.size(), reread.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    ASSERT_EQ(std::memcmp(points[i].data(), reread.points[i].data(), 12), 0) << i;
  }
  EXPECT_EQ(client->Get("/api/layers/7/info")->status, 404);
}

TEST_F(ServerFixture, LodNodesOverHttpCoverEveryPointOnce) {
  layers->add(root / "sub" / "scan.pcd");
  start({});
  auto hierarchy = client->Get("/api/layers/0/lod.json");
  ASSERT_TRUE(hierarchy);
  ASSERT_EQ(hierarchy->status, 200) << hierarchy->body;
  const json nodes = json::parse(hierarchy->body)["nodes"];
  ASSERT_GT(nodes.size(), 1u);
  EXPECT_EQ(client->Get("/api/layers/0/points.bin")->status, 409);
  std::multiset<std::tuple<float, float, float>> served, expected;
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    auto blob = client->Get("/api/layers/0/lod/" + std::to_string(n) + ".bin");
    ASSERT_TRUE(blob);
    const auto points = decode_positions(
        {reinterpret_cast<const std::byte*>(blob->body.data()), blob->body.size()});
    EXPECT_EQ(points.size(), nodes[n]["points"].get<std::size_t>());
    for (const auto& p : points) served.insert({p.x(), p.y(), p.z()});
  }
  for (const auto& p : cloud.points) expected.insert({p.x(), p.y(), p.z()});
  EXPECT_EQ(served, expected);
  EXPECT_EQ(client->Get("/api/layers/0/lod/" + std::to_string(nodes.size()) + ".bin")->status, 404);
}

TEST_F(ServerFixture, BrowsesAndOpensOnlyUnderTheRoot) {
  start_serving_root();
  auto top = client->Get("/api/files?path=");
  ASSERT_TRUE(top);
  const json listing = json::parse(top->body);
  EXPECT_EQ(listing["dirs"], json::array({"sub"}));  // `outside` links out of the root: hidden
  EXPECT_TRUE(listing["files"].empty());             // notes.md is not a viewable format
  auto sub = json::parse(client->Get("/api/files?path=sub")->body);
  ASSERT_EQ(sub["files"].size(), 1u);
  EXPECT_EQ(sub["files"][0]["name"], "scan.pcd");
  EXPECT_EQ(client->Get("/api/files?path=..")->status, 404);
  EXPECT_EQ(client->Get("/api/files?path=outside")->status, 404);
  EXPECT_EQ(client->Post("/api/open?path=../secret.txt")->status, 404);
  EXPECT_EQ(client->Post("/api/open?path=outside/secret.txt")->status, 404);
  auto opened = client->Post("/api/open?path=sub/scan.pcd");
  ASSERT_TRUE(opened);
  ASSERT_EQ(opened->status, 200) << opened->body;
  EXPECT_EQ(json::parse(opened->body)["id"], 0);
}

TEST_F(ServerFixture, StreamsRunEventsAsServerSentEvents) {
  auto events = std::make_shared<EventLog>();
  const json started = pipeline::events::pipeline_started("p.json", "", json::array());
  const json finished =
      pipeline::events::pipeline_finished(pipeline::events::run_status::kOk, 0.5, "");
  events->append(started);
  events->append(finished);
  events->close();
  start({}, events);
  auto stream = client->Get("/api/events");
  ASSERT_TRUE(stream);
  EXPECT_EQ(stream->get_header_value("Content-Type"), "text/event-stream");
  EXPECT_NE(stream->body.find("data: " + started.dump() + "\n\n"), std::string::npos);
  EXPECT_NE(stream->body.find("data: " + finished.dump() + "\n\n"), std::string::npos);
  EXPECT_NE(stream->body.find("event: end"), std::string::npos);
}

TEST_F(ServerFixture, APortInUseIsRefused) {
  start({});
  ServerOptions second;
  second.web_dir = web;
  second.port = port();
  ViewerServer other(second, layers);
  try {
    other.start();
    FAIL() << "a second server listened on port " << port();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot listen"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(std::to_string(port())), std::string::npos) << e.what();
  }
  EXPECT_EQ(client->Get("/app.js")->status, 200);  // the first one is unaffected
}

TEST_F(ServerFixture, ALoopbackServerAnswersOnlyLoopbackHostNames) {
  start({});
  const std::string p = std::to_string(port());
  for (const std::string& host :
       std::vector<std::string>{"127.0.0.1:" + p, "localhost:" + p, "LOCALHOST:" + p, "[::1]:" + p,
                                "127.0.0.1", "localhost"}) {
    EXPECT_EQ(raw_get(port(), "/app.js", host).rfind("HTTP/1.1 200", 0), 0u) << host;
  }
  for (const std::string& host :
       std::vector<std::string>{"evil.example:" + p, "evil.example", "127.0.0.1.nip.io:" + p,
                                "127.0.0.1:" + std::to_string(port() + 1), "x"}) {
    const std::string response = raw_get(port(), "/api/layers", host);
    EXPECT_EQ(response.rfind("HTTP/1.1 421", 0), 0u) << host << "\n" << response;
    EXPECT_NE(response.find("wrong Host header"), std::string::npos) << host;
  }
}

TEST_F(ServerFixture, ErrorsNeverShowServerPaths) {
  test::write_bytes((root / "sub" / "bad.pcd").string(), "VERSION .7\nFIELDS x\n");
  start_serving_root();
  auto opened = client->Post("/api/open?path=sub/bad.pcd");
  ASSERT_TRUE(opened);
  // The file is read at open (a later swap must not redirect it), so its error comes now, in
  // the same words; the layer stays registered (id 0: the first) and says it again each time.
  ASSERT_EQ(opened->status, 422) << opened->body;
  EXPECT_EQ(json::parse(opened->body)["error"].get<std::string>().rfind("sub/bad.pcd", 0), 0u);
  EXPECT_EQ(opened->body.find(dir.path().string()), std::string::npos) << opened->body;
  const std::string id = "0";
  for (const std::string route : {"/info", "/points.bin", "/lod.json"}) {
    auto res = client->Get("/api/layers/" + id + route);
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 422) << route;
    const std::string error = json::parse(res->body)["error"];
    EXPECT_EQ(error.rfind("sub/bad.pcd", 0), 0u) << error;  // relative to the root
    EXPECT_EQ(res->body.find(dir.path().string()), std::string::npos) << res->body;
    for (const auto& [name, value] : res->headers) {
      EXPECT_EQ(value.find(dir.path().string()), std::string::npos) << name << ": " << value;
      EXPECT_NE(name, "EXCEPTION_WHAT");
    }
  }
  auto huge = client->Get("/api/layers/99999999999999999999999999/info");
  ASSERT_TRUE(huge);
  EXPECT_EQ(huge->status, 404);
  EXPECT_NE(huge->body.find("no such id"), std::string::npos) << huge->body;
}

// A token of a message ends at a space; the root's path need not, so it is cut as a whole.
// A file swapped for a symlink to one outside the root after it was opened is never read: the
// server reads it at open, right after checking the path.
TEST_F(ServerFixture, AFileSwappedForASymlinkAfterOpenIsNotFollowed) {
  test::write_bytes((root / "swap.xyz").string(), "0 0 0\n1 1 1\n2 2 2\n");
  test::write_bytes((dir.path() / "outside.xyz").string(), "0 0 0\n1 1 1\n2 2 2\n3 3 3\n4 4 4\n");
  start_serving_root();
  auto opened = client->Post("/api/open?path=swap.xyz");
  ASSERT_TRUE(opened);
  ASSERT_EQ(opened->status, 200) << opened->body;
  const std::string id = std::to_string(json::parse(opened->body)["id"].get<int>());
  fs::remove(root / "swap.xyz");
  fs::create_symlink(dir.path() / "outside.xyz", root / "swap.xyz");
  auto info = client->Get("/api/layers/" + id + "/info");
  ASSERT_TRUE(info);
  ASSERT_EQ(info->status, 200) << info->body;
  EXPECT_NE(info->body.find("\"points\":3"), std::string::npos) << info->body;
  EXPECT_EQ(info->body.find("\"points\":5"), std::string::npos) << info->body;
}

TEST_F(ServerFixture, ErrorsNeverShowServerPathsWithSpaces) {
  const fs::path spaced = dir.path() / "my data" / "sp root";
  fs::create_directories(spaced / "in dir");
  test::write_bytes((spaced / "in dir" / "bad.xyz").string(), "1 2 x\n");
  ServerOptions options;
  options.browse_root = spaced;
  options.mode = "serve";
  start(options);
  auto opened = client->Post("/api/open?path=in%20dir/bad.xyz");
  ASSERT_TRUE(opened);
  ASSERT_EQ(opened->status, 422) << opened->body;  // read at open; layer 0 keeps the error
  auto res = client->Get("/api/layers/0/info");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 422);
  const std::string error = json::parse(res->body)["error"];
  EXPECT_EQ(error.rfind("in dir/bad.xyz", 0), 0u) << error;
  EXPECT_EQ(error.find("data"), std::string::npos) << error;
  EXPECT_EQ(error.find("root"), std::string::npos) << error;
}

TEST(ServerSetup, BadFilesAndFoldersGiveClearErrors) {
  test::TempDir dir;
  LayerStore layers;
  EXPECT_THROW(layers.add(dir.file("missing.pcd")), IoError);
  fs::create_directory(dir.path() / "folder.pcd");
  try {
    layers.add(dir.path() / "folder.pcd");
    ADD_FAILURE() << "a folder was added as a layer";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
  test::write_bytes(dir.file("bad.pcd"), "VERSION .7\nFIELDS x\n");
  const std::size_t id = layers.add(dir.file("bad.pcd"));
  EXPECT_THROW(layers.get(id), IoError);
  EXPECT_THROW(layers.get(id), IoError);  // and again: the failure is not cached as success
  ViewerServer server({.web_dir = dir.path()}, std::make_shared<LayerStore>());
  EXPECT_THROW(server.start(), InvalidArgument);  // no index.html
  EXPECT_TRUE(is_loopback_host("127.0.0.1"));
  EXPECT_TRUE(is_loopback_host("localhost"));
  EXPECT_TRUE(is_loopback_host("127.1.2.3"));
  EXPECT_TRUE(is_loopback_host("::1"));
  EXPECT_FALSE(is_loopback_host("0.0.0.0"));
  EXPECT_FALSE(is_loopback_host("127.0.0.1.nip.io"));
  EXPECT_FALSE(is_loopback_host("127.evil.example"));
  EXPECT_FALSE(is_loopback_host(""));
  fs::create_directories(dir.path() / "web");
  std::ofstream(dir.path() / "web" / "index.html") << "<!doctype html>";
  ViewerServer no_host({.host = "", .web_dir = dir.path() / "web"}, std::make_shared<LayerStore>());
  EXPECT_THROW(no_host.start(), InvalidArgument);
}

}  // namespace
}  // namespace cloudforge::viewer
