// The pipeline editor's API over raw HTTP: stage declarations, validation as `cloudforge validate`
// reports it, the token every save and run needs, cross-origin refusals, and pipelines confined
// to the workspace (no `..`, absolute paths or symlinks out) for saves, readers and writers.
#include <chrono>
#include <fstream>
#include <map>
#include <thread>

#include "cloudforge/io/io.hpp"
#include "cloudforge/pipeline/pipeline.hpp"
#include "cloudforge/pipeline/registry.hpp"
#include "viewer/server_fixture.hpp"

namespace cloudforge::viewer {
namespace {

using nlohmann::json;

struct EditorFixture : ServerFixture {
  void SetUp() override {
    ServerFixture::SetUp();
    ServerOptions options;
    options.browse_root = root;
    options.mode = "serve";
    options.editor = true;
    start(options);
  }
  RawResponse post(const std::string& target, const std::string& body,
                   const std::string& extra_headers) {
    return parse_raw_response(raw_exchange(
        port(), "POST " + target + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port()) +
                    "\r\n" + extra_headers + "Content-Length: " + std::to_string(body.size()) +
                    "\r\nConnection: close\r\n\r\n" + body));
  }
  std::string token_header() const { return "X-Cloudforge-Token: " + server->token() + "\r\n"; }
  RawResponse post_with_token(const std::string& target, const std::string& body) {
    return post(target, body, token_header());
  }
  json get_json(const std::string& target) {
    const RawResponse r = parse_raw_response(raw_get(port(), target));
    EXPECT_EQ(r.status, 200) << target << " " << r.body;
    return json::parse(r.body);
  }
  // reader -> voxel -> writer, with the given files.
  static std::string pipeline(const std::string& in, const std::string& out, double voxel = 0.05) {
    return json{{"pipeline",
                 {{{"type", "readers.pcd"}, {"tag", "read"}, {"filename", in}},
                  {{"type", "filters.voxel"}, {"tag", "voxel"}, {"voxel_size", voxel}},
                  {{"type", "writers.ply"}, {"tag", "write"}, {"filename", out}}}}}
        .dump();
  }
  // Polls until the latest run is no longer running (the run is tiny; the bound only stops a
  // hang).
  json wait_for_runs() {
    for (int i = 0; i < 600; ++i) {
      const json runs = get_json("/api/runs")["runs"];
      if (!runs.empty() && runs[0]["status"] != "running") return runs;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ADD_FAILURE() << "the run did not finish";
    return json::array();
  }
};

// Confinement knows a stage's files only from its declaration: a string parameter that names a
// file (an image, a file pattern, a pose file, an output) must be declared as one.
TEST(EditorConfinement, EveryParameterNamingAFileIsDeclared) {
  for (const auto* s : pipeline::StageRegistry::builtin().all()) {
    const auto declared = pipeline::file_params(*s);
    for (const pipeline::ParamSpec& p : s->params) {
      const bool names_file = p.name.ends_with("_out") ||
                              p.description.find("image") != std::string::npos ||
                              p.description.find("file pattern") != std::string::npos ||
                              p.description.find(".json") != std::string::npos;
      if (p.type != pipeline::ParamType::String || !names_file) continue;
      EXPECT_NE(std::find(declared.begin(), declared.end(), p.name), declared.end())
          << s->name << "." << p.name << " names a file but is not declared as one";
    }
  }
}

TEST_F(EditorFixture, TheUrlCarriesA128BitToken) {
  const std::string token = server->token();
  EXPECT_EQ(token.size(), 32u);
  EXPECT_EQ(token.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_NE(server->url().find("/?token=" + token), std::string::npos);
  EXPECT_TRUE(get_json("/api/config")["editor"].get<bool>());
}

TEST_F(EditorFixture, StagesAreTheRegistrysDeclarations) {
  const json stages = get_json("/api/stages");
  const auto all = pipeline::StageRegistry::builtin().all();
  ASSERT_EQ(stages.size(), all.size());
  for (std::size_t i = 0; i < all.size(); ++i) EXPECT_EQ(stages[i], all[i]->to_json());
}

TEST_F(EditorFixture, ValidateReportsWhatValidateReports) {
  const std::string bad = pipeline("sub/scan.pcd", "out.ply", -1);
  const json report = json::parse(post("/api/validate", bad, "").body);
  EXPECT_FALSE(report["ok"].get<bool>());
  ASSERT_EQ(report["problems"].size(), 1u) << report.dump();
  const json& p = report["problems"][0];
  EXPECT_EQ(p["stage_index"], 1);
  EXPECT_EQ(p["tag"], "voxel");
  EXPECT_EQ(p["param"], "voxel_size");
  try {
    pipeline::parse_pipeline(bad, "pipeline");
    ADD_FAILURE() << "the library accepted it";
  } catch (const pipeline::PipelineError& e) {
    EXPECT_EQ(p["message"], e.problems().at(0).message);
    EXPECT_EQ(p["text"], e.what());
  }
  // Not JSON at all: one problem, as validate says it.
  const json broken = json::parse(post("/api/validate", "[{", "").body);
  EXPECT_FALSE(broken["ok"].get<bool>());
  ASSERT_EQ(broken["problems"].size(), 1u) << broken.dump();
  EXPECT_FALSE(broken["problems"][0]["message"].get<std::string>().empty());
  const json good =
      json::parse(post("/api/validate", pipeline("sub/scan.pcd", "out.ply"), "").body);
  EXPECT_TRUE(good["ok"].get<bool>()) << good.dump();
  EXPECT_EQ(good["stages"][2]["inputs"], json::array({"voxel"}));
}

TEST_F(EditorFixture, SavesAndRunsNeedTheToken) {
  const std::string body = pipeline("sub/scan.pcd", "out.ply");
  std::string wrong = server->token();
  wrong[0] = wrong[0] == 'a' ? 'b' : 'a';
  for (const std::string& headers :
       {std::string(), "X-Cloudforge-Token: " + wrong + "\r\n",
        std::string("X-Cloudforge-Token: \r\n"), token_header() + token_header()}) {
    for (const std::string target : {"/api/pipeline?path=p.json", "/api/run"}) {
      const RawResponse r =
          post(target, target == "/api/run" ? R"({"path":"p.json"})" : body, headers);
      EXPECT_EQ(r.status, 403) << target << " " << headers;
      EXPECT_NE(json::parse(r.body)["error"].get<std::string>().find("X-Cloudforge-Token"),
                std::string::npos);
    }
  }
  EXPECT_FALSE(fs::exists(root / "p.json"));
  EXPECT_FALSE(fs::exists(root / ".cloudforge" / "runs"));
}

TEST_F(EditorFixture, CrossOriginSavesAreRefusedEvenWithTheToken) {
  const RawResponse r = post("/api/pipeline?path=p.json", pipeline("sub/scan.pcd", "out.ply"),
                             token_header() + "Origin: http://evil.example\r\n");
  EXPECT_EQ(r.status, 403);
  EXPECT_FALSE(fs::exists(root / "p.json"));
  EXPECT_EQ(post("/api/run", R"({"path":"p.json"})", token_header() + "Origin: null\r\n").status,
            403);
  EXPECT_FALSE(fs::exists(root / ".cloudforge" / "runs"));
  const std::string own = "Origin: http://127.0.0.1:" + std::to_string(port()) + "\r\n";
  EXPECT_EQ(post("/api/pipeline?path=p.json", "[]", token_header() + own).status, 200);
}

TEST_F(EditorFixture, SavePathsOutsideTheWorkspaceAreRefused) {
  std::ofstream(dir.path() / "victim.json") << "{}";
  fs::create_symlink(dir.path() / "victim.json", root / "link.json");
  const std::string absolute = (dir.path() / "abs.json").string();
  for (const std::string& path : {std::string("../x.json"), std::string("sub/../../x.json"),
                                  absolute, std::string("outside/x.json"), std::string("link.json"),
                                  std::string("missing/x.json"), std::string("notes.md")}) {
    const RawResponse r = post_with_token("/api/pipeline?path=" + path, "[]");
    EXPECT_EQ(r.status, 403) << path << " " << r.body;
    EXPECT_EQ(json::parse(r.body)["error"].get<std::string>().rfind("refused: ", 0), 0u) << r.body;
  }
  EXPECT_FALSE(fs::exists(dir.path() / "x.json"));
  EXPECT_FALSE(fs::exists(dir.path() / "abs.json"));
  std::ifstream victim(dir.path() / "victim.json");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(victim), {}), "{}");
}

TEST_F(EditorFixture, ReadersAndWritersOutsideTheWorkspaceAreRefused) {
  write_point_cloud((dir.path() / "secret.pcd").string(), cloud);
  const std::string absolute = (dir.path() / "secret.pcd").string();
  struct Case {
    std::string in, out, param;
  };
  for (const Case& c :
       {Case{"../secret.pcd", "out.ply", "filename"}, Case{absolute, "out.ply", "filename"},
        Case{"outside/secret.pcd", "out.ply", "filename"},
        Case{"sub/scan.pcd", "../out.ply", "filename"},
        Case{"sub/scan.pcd", "outside/out.ply", "filename"},
        Case{"sub/scan.pcd", (dir.path() / "out.ply").string(), "filename"}}) {
    const std::string text = pipeline(c.in, c.out);
    const json report = json::parse(post("/api/validate", text, "").body);
    ASSERT_FALSE(report["ok"].get<bool>()) << c.in << " -> " << c.out;
    EXPECT_NE(report["problems"][0]["message"].get<std::string>().find("outside the workspace"),
              std::string::npos)
        << report.dump();
    const RawResponse run = post_with_token(
        "/api/run", json{{"path", "p.json"}, {"pipeline", json::parse(text)}}.dump());
    EXPECT_EQ(run.status, 422) << run.body;
    EXPECT_EQ(json::parse(run.body)["check"]["problems"][0]["param"], c.param);
  }
  EXPECT_FALSE(fs::exists(dir.path() / "out.ply"));
  // A stage's other outputs are confined too (registration.icp's transform_out).
  const json icp = {
      {"pipeline",
       {{{"type", "readers.pcd"}, {"tag", "a"}, {"filename", "sub/scan.pcd"}},
        {{"type", "readers.pcd"}, {"tag", "b"}, {"filename", "sub/scan.pcd"}},
        {{"type", "registration.icp"}, {"inputs", {"a", "b"}}, {"transform_out", "../pose.txt"}},
        {{"type", "writers.ply"}, {"filename", "out.ply"}}}}};
  const json report = json::parse(post("/api/validate", icp.dump(), "").body);
  ASSERT_FALSE(report["problems"].empty()) << report.dump();
  EXPECT_EQ(report["problems"][0]["param"], "transform_out") << report.dump();
}

TEST_F(EditorFixture, AGoodSaveAndRunWorksAndOneRunsAtATime) {
  const json slow = {{"pipeline",
                      {{{"type", "readers.pcd"}, {"tag", "read"}, {"filename", "sub/scan.pcd"}},
                       {{"type", "filters.delay"}, {"tag", "wait"}, {"seconds", 1}},
                       {{"type", "writers.ply"}, {"tag", "write"}, {"filename", "out.ply"}}}}};
  RawResponse r = post_with_token("/api/pipeline?path=sub/p.json", slow.dump());
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(json::parse(std::ifstream(root / "sub" / "p.json")), slow);
  EXPECT_EQ(get_json("/api/pipelines")["pipelines"], json::array({"sub/p.json"}));
  EXPECT_EQ(get_json("/api/pipeline?path=sub/p.json")["pipeline"], slow);
  r = post_with_token("/api/run", R"({"path":"sub/p.json"})");
  ASSERT_EQ(r.status, 202) << r.body;
  const std::string id = json::parse(r.body)["run"];
  // The delay holds the first run: a second one is refused while it lasts.
  EXPECT_EQ(post_with_token("/api/run", R"({"path":"sub/p.json"})").status, 409);
  const json runs = wait_for_runs();
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0]["id"], id);
  EXPECT_EQ(runs[0]["status"], "ok") << runs.dump();
  EXPECT_TRUE(fs::is_regular_file(root / "out.ply"));
  EXPECT_TRUE(fs::is_regular_file(root / ".cloudforge" / "runs" / id / "events.jsonl"));
  // The finished run's events replay on the monitor's stream, ending with `end`.
  const RawResponse events = parse_raw_response(raw_get(port(), "/api/events?run=" + id));
  EXPECT_NE(events.body.find("pipeline_finished"), std::string::npos);
  EXPECT_NE(events.body.find("event: end"), std::string::npos);
  EXPECT_EQ(parse_raw_response(raw_get(port(), "/api/events?run=nope")).status, 404);
}

// Runs share one cache: run again after changing the last stage, and only it runs.
TEST_F(EditorFixture, RunningAgainRecomputesOnlyWhatChanged) {
  json p = {{"pipeline",
             {{{"type", "readers.pcd"}, {"tag", "read"}, {"filename", "sub/scan.pcd"}},
              {{"type", "filters.voxel"}, {"tag", "voxel"}, {"voxel_size", 0.05}},
              {{"type", "writers.ply"}, {"tag", "write"}, {"filename", "out.ply"}}}}};
  const auto run_and_statuses = [&] {
    const RawResponse r =
        post_with_token("/api/run", json{{"path", "p.json"}, {"pipeline", p}}.dump());
    EXPECT_EQ(r.status, 202) << r.body;
    const std::string id = json::parse(r.body)["run"];
    EXPECT_EQ(wait_for_runs()[0]["status"], "ok");
    std::map<std::string, std::string> status;
    std::ifstream in(root / ".cloudforge" / "runs" / id / "events.jsonl");
    for (std::string line; std::getline(in, line);) {
      const json e = json::parse(line);
      if (e["event"] == "stage_finished") status[e["stage"]] = e["status"];
    }
    return status;
  };
  EXPECT_EQ(run_and_statuses()["voxel"], "done");
  auto again = run_and_statuses();
  EXPECT_EQ(again["voxel"], "cached");
  EXPECT_EQ(again["write"], "cached");
  p["pipeline"][2]["encoding"] = "ascii";
  again = run_and_statuses();
  EXPECT_EQ(again["voxel"], "cached");
  EXPECT_EQ(again["write"], "done");
  p["pipeline"][1]["voxel_size"] = 0.1;
  again = run_and_statuses();
  EXPECT_EQ(again["voxel"], "done");
  EXPECT_EQ(again["write"], "done");
}

TEST_F(EditorFixture, AFailedRunIsReportedAndTheNextOneMayStart) {
  std::ofstream(root / "broken.pcd") << "not a point cloud";
  RawResponse r = post_with_token(
      "/api/run",
      json{{"path", "p.json"}, {"pipeline", json::parse(pipeline("broken.pcd", "out.ply"))}}
          .dump());
  ASSERT_EQ(r.status, 202) << r.body;
  const json runs = wait_for_runs();
  ASSERT_FALSE(runs.empty());
  EXPECT_EQ(runs[0]["status"], "failed");
  const std::string error = runs[0]["error"];
  EXPECT_NE(error.find("broken.pcd"), std::string::npos) << error;
  EXPECT_EQ(error.find(root.string()), std::string::npos) << "no server path: " << error;
  r = post_with_token(
      "/api/run",
      json{{"path", "p.json"}, {"pipeline", json::parse(pipeline("sub/scan.pcd", "out.ply"))}}
          .dump());
  EXPECT_EQ(r.status, 202) << r.body;
  EXPECT_EQ(wait_for_runs()[0]["status"], "ok");
}

// Stopping the server cancels a run in progress instead of waiting for it (a minute here).
TEST_F(EditorFixture, StoppingTheServerCancelsItsRun) {
  const json slow = {{"pipeline",
                      {{{"type", "readers.pcd"}, {"filename", "sub/scan.pcd"}},
                       {{"type", "filters.delay"}, {"seconds", 60}},
                       {{"type", "writers.ply"}, {"filename", "out.ply"}}}}};
  const RawResponse r =
      post_with_token("/api/run", json{{"path", "p.json"}, {"pipeline", slow}}.dump());
  ASSERT_EQ(r.status, 202) << r.body;
  const std::string id = json::parse(r.body)["run"];
  server.reset();
  std::ifstream in(root / ".cloudforge" / "runs" / id / "run.json");
  EXPECT_EQ(json::parse(in)["status"], "cancelled");
  EXPECT_FALSE(fs::exists(root / "out.ply"));
}

}  // namespace
}  // namespace cloudforge::viewer
