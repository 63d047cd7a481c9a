// The editor attacked over raw HTTP: files a pipeline would reach outside the workspace through
// links (dangling ones, a writer's derived names), the server's own .cloudforge folder, and
// bodies that cost far more than their size.
#include <fstream>
#include <thread>

#include "cloudforge/io/io.hpp"
#include "viewer/server_fixture.hpp"

namespace cloudforge::viewer {
namespace {

using nlohmann::json;

struct HostileEditor : ServerFixture {
  fs::path victim = dir.path() / "victim.txt";
  void SetUp() override {
    ServerFixture::SetUp();
    std::ofstream(victim) << "precious";
    ServerOptions options;
    options.browse_root = root;
    options.mode = "serve";
    options.editor = true;
    start(options);
  }
  RawResponse post(const std::string& target, const std::string& body) {
    return parse_raw_response(raw_exchange(
        port(), "POST " + target + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port()) +
                    "\r\nX-Cloudforge-Token: " + server->token() + "\r\nContent-Length: " +
                    std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body));
  }
  // Validation and a run of `stages` both refuse it, naming `param`.
  void expect_refused(const json& stages, const std::string& param,
                      const std::string& why = "outside the workspace") {
    const json text = {{"pipeline", stages}};
    const json report = json::parse(post("/api/validate", text.dump()).body);
    ASSERT_FALSE(report["ok"].get<bool>()) << stages.dump();
    EXPECT_EQ(report["problems"][0]["param"], param) << report.dump();
    EXPECT_NE(report["problems"][0]["message"].get<std::string>().find(why), std::string::npos)
        << report.dump();
    const RawResponse run = post("/api/run", json{{"path", "p.json"}, {"pipeline", text}}.dump());
    EXPECT_EQ(run.status, 422) << run.body;
  }
  std::string victim_text() const {
    std::ifstream in(victim);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  static json reader() {
    return {{"type", "readers.pcd"}, {"tag", "read"}, {"filename", "sub/scan.pcd"}};
  }
};

// A dangling link inside the workspace names a file outside: the writer would create it there.
TEST_F(HostileEditor, AWriterThroughADanglingLinkIsRefused) {
  fs::create_symlink(dir.path() / "created.ply", root / "dangling.ply");
  expect_refused({reader(), {{"type", "writers.ply"}, {"filename", "dangling.ply"}}}, "filename");
  EXPECT_FALSE(fs::exists(dir.path() / "created.ply"));
}

// The server's own folder holds other runs' records and the cache a later run trusts: a
// pipeline overwriting a cached stage result would poison every run after it.
TEST_F(HostileEditor, PipelinesAndSavesStayOutOfTheServersFolder) {
  fs::create_directories(root / ".cloudforge" / "cache" / "stages");
  fs::create_directories(root / ".cloudforge" / "runs" / "old");
  for (const std::string& file : {std::string(".cloudforge/cache/stages/0123456789abcdef.ply"),
                                  std::string(".cloudforge/x.ply"),
                                  (root / ".cloudforge" / "runs" / "old" / "x.ply").string()}) {
    expect_refused({reader(), {{"type", "writers.ply"}, {"filename", file}}}, "filename",
                   ".cloudforge");
    EXPECT_FALSE(fs::exists(root / file)) << file;
  }
  expect_refused({{{"type", "readers.ply"}, {"filename", ".cloudforge/cache/stages/a.ply"}},
                  {{"type", "writers.ply"}, {"filename", "out.ply"}}},
                 "filename", ".cloudforge");
  // Saving: a forged run record would be listed by /api/runs, a cache entry trusted.
  std::ofstream(root / ".cloudforge" / "runs" / "old" / "run.json") << R"({"status":"ok"})";
  fs::create_symlink(root / ".cloudforge" / "runs" / "old" / "run.json", root / "alias.json");
  for (const std::string& path :
       {std::string(".cloudforge/runs/old/run.json"),
        std::string(".cloudforge/cache/stages/a.json"), std::string("alias.json")}) {
    const RawResponse r = post("/api/pipeline?path=" + path, R"({"status":"forged"})");
    EXPECT_EQ(r.status, 403) << path << " " << r.body;
  }
  std::ifstream record(root / ".cloudforge" / "runs" / "old" / "run.json");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(record), {}), R"({"status":"ok"})");
  EXPECT_FALSE(fs::exists(root / ".cloudforge" / "cache" / "stages" / "a.json"));
}

// A writer derives names from its filename (NAME_LABEL.pcd per label of split_field, NAME.mtl and
// NAME.png beside a textured OBJ) and writes through a link any of them is.
TEST_F(HostileEditor, AWritersDerivedFilesMayNotBeLinksOut) {
  fs::create_symlink(victim, root / "parts_0.pcd");
  const json clusters = {{"type", "segmentation.euclidean_clusters"}, {"tolerance", 0.5}};
  expect_refused(
      {reader(),
       clusters,
       {{"type", "writers.pcd"}, {"filename", "parts.pcd"}, {"split_field", "cluster_id"}}},
      "filename");
  fs::create_symlink(victim, root / "model.mtl");
  fs::create_symlink(dir.path() / "nowhere.png", root / "model.png");
  expect_refused({reader(), {{"type", "writers.obj"}, {"filename", "model.obj"}}}, "filename");
  EXPECT_EQ(victim_text(), "precious");
  // Links inside the workspace stay fine.
  fs::create_symlink(root / "sub" / "scan.pcd", root / "inside_0.pcd");
  const json ok = json::parse(
      post("/api/validate",
           json{{"pipeline", {reader(), {{"type", "writers.pcd"}, {"filename", "inside.pcd"}}}}}
               .dump())
          .body);
  EXPECT_TRUE(ok["ok"].get<bool>()) << ok.dump();
}

// A frame pattern's folder is inside, but one of its matches may be a link out (read, fused and
// written back inside the workspace, where the viewer shows it).
TEST_F(HostileEditor, AFramePatternMayNotMatchALinkOut) {
  fs::create_directories(root / "frames");
  std::ofstream(root / "frames" / "a_depth.png") << "x";
  fs::create_symlink(victim, root / "frames" / "b_depth.png");
  fs::create_symlink(dir.path(), root / "x*");  // wildcards in a folder part are taken literally
  for (const std::string& depth :
       {std::string("frames/*_depth.png"), std::string("x*/victim.txt"), std::string("x*/*.txt")}) {
    expect_refused({{{"type", "rgbd.fuse"}, {"depth", depth}, {"intrinsics", "intrinsics.json"}},
                    {{"type", "writers.ply"}, {"filename", "mesh.ply"}}},
                   "depth");
  }
}

// Saved indented, n nested brackets take n^2 bytes: a 20 KB body made a 200 MB file.
TEST_F(HostileEditor, ASaveNestedFarDeeperThanAPipelineIsRefused) {
  const std::size_t depth = 10000;
  const RawResponse r =
      post("/api/pipeline?path=deep.json", std::string(depth, '[') + std::string(depth, ']'));
  EXPECT_EQ(r.status, 400) << r.body;
  EXPECT_FALSE(fs::exists(root / "deep.json"));
  const std::string nested_64 = std::string(64, '[') + std::string(64, ']');
  EXPECT_EQ(post("/api/pipeline?path=ok.json", nested_64).status, 200);
}

// A file name that is not UTF-8 (any byte string is a Linux name) made every JSON answer that
// named it throw: one such file in the workspace broke the whole pipeline list.
TEST_F(HostileEditor, NamesThatAreNotUtf8AreAnsweredNotThrown) {
  std::ofstream(root / "sub" / "\xff.json") << "[]";
  std::ofstream(root / "sub" / "good.json") << "[]";
  const RawResponse list = parse_raw_response(raw_get(port(), "/api/pipelines"));
  ASSERT_EQ(list.status, 200) << list.body;
  EXPECT_NE(json::parse(list.body)["pipelines"].dump().find("sub/good.json"), std::string::npos);
  const RawResponse read = parse_raw_response(raw_get(port(), "/api/pipeline?path=%C0%AE.json"));
  EXPECT_EQ(read.status, 404) << read.body;
  EXPECT_NE(json::parse(read.body)["error"].get<std::string>().find("no .json file"),
            std::string::npos)
      << read.body;
}

// Problems name files as the user wrote them: the server's own path to the workspace is cut
// wherever it appears, not only at the start of a message.
TEST_F(HostileEditor, ProblemsDoNotShowTheServersPath) {
  const json report = json::parse(
      post("/api/validate",
           json{{"pipeline", {reader(), {{"type", "writers.ply"}, {"filename", "nofolder/o.ply"}}}}}
               .dump())
          .body);
  ASSERT_FALSE(report["ok"].get<bool>()) << report.dump();
  const std::string message = report["problems"][0]["message"];
  EXPECT_NE(message.find("nofolder/o.ply"), std::string::npos) << message;
  EXPECT_EQ(report.dump().find(fs::canonical(root).string()), std::string::npos) << report.dump();
}

}  // namespace
}  // namespace cloudforge::viewer
