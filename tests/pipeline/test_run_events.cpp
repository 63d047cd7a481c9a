// The run events against their one definition: the names in cloudforge/pipeline/events.hpp and
// web/schema/run_events.schema.json agree, every event real runs emit (and the monitor forwards)
// matches the schema, and the web front end spells no event name itself.
#include <gtest/gtest.h>

#include <atomic>
#include <cctype>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "cloudforge/io/io.hpp"
#include "cloudforge/pipeline/events.hpp"
#include "cloudforge/pipeline/executor.hpp"
#include "cloudforge/viewer/monitor_feed.hpp"
#include "pipeline/recorded_events.hpp"
#include "support/json_schema.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;
using namespace cloudforge::pipeline;
using nlohmann::json;
namespace field = events::field;

namespace {

const json& schema() {
  static const json s = test::read_json_file(CLOUDFORGE_RUN_EVENTS_SCHEMA);
  return s;
}

std::set<std::string> schema_names() {
  std::set<std::string> names;
  for (const json& n : schema().at("properties").at("event").at("enum")) names.insert(n);
  return names;
}

// `e` as emitted: with its time.
json timed(json e) {
  e[field::kTime] = 0.5;
  return e;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += "\n  " + l;
  return s;
}

Pipeline make(const std::string& text, const test::TempDir& dir) {
  PipelineOverrides o;
  o.variables = {{"d", dir.path().string()}};
  return parse_pipeline(text, "events.json", StageRegistry::builtin(), o);
}

// Checks every event against the schema and adds its name to `seen`.
void expect_conform(const std::vector<json>& events, std::set<std::string>& seen) {
  ASSERT_FALSE(events.empty());
  for (const json& e : events) {
    EXPECT_EQ(test::schema_errors(schema(), e), std::vector<std::string>{})
        << e.dump() << joined(test::schema_errors(schema(), e));
    seen.insert(std::string(events::name_of(e)));
  }
}

// A diamond over an organized scan with a delay (progress), a mesh, a merge that fills arrays
// (stage warnings) and a stage nobody uses (a pipeline warning).
const char* kBusy = R"([
  {"type": "synth.range_scan", "tag": "scan", "width": 32, "height": 24},
  {"type": "filters.delay", "tag": "wait", "seconds": 0.3, "inputs": "scan"},
  {"type": "readers.pcd", "tag": "bare", "filename": "${d}/bare.pcd"},
  {"type": "filters.merge", "tag": "both", "inputs": ["wait", "bare"]},
  {"type": "writers.pcd", "tag": "out", "filename": "${d}/out.pcd"},
  {"type": "readers.obj", "tag": "mesh", "filename": "${d}/square.obj"},
  {"type": "writers.ply", "tag": "mesh_out", "inputs": "mesh", "filename": "${d}/square.ply"},
  {"type": "filters.transform", "tag": "unused", "inputs": "scan",
   "matrix": [1,0,0,5, 0,1,0,0, 0,0,1,0, 0,0,0,1]}
])";

}  // namespace

TEST(RunEvents, HeaderAndSchemaNameTheSameEvents) {
  std::set<std::string> header;
  for (std::string_view n : events::kAllEvents) {
    EXPECT_TRUE(header.insert(std::string(n)).second) << "listed twice in events.hpp: " << n;
  }
  EXPECT_EQ(header, schema_names());
  // Each name has its definition, and the top-level oneOf offers exactly those definitions.
  std::set<std::string> offered;
  for (const json& branch : schema().at("oneOf")) offered.insert(branch.at("$ref"));
  std::set<std::string> wanted;
  for (const std::string& n : schema_names()) {
    wanted.insert("#/$defs/" + n);
    const json& def = schema().at("$defs").at(n);
    EXPECT_EQ(def.at("properties").at(field::kEvent).at("const"), n);
    for (const char* f : {field::kEvent, field::kTime}) {
      EXPECT_NE(std::find(def.at("required").begin(), def.at("required").end(), f),
                def.at("required").end())
          << n << " must require " << f;
    }
  }
  EXPECT_EQ(offered, wanted);
}

TEST(RunEvents, TheCheckerCatchesWhatTheSchemaForbids) {
  const json good = timed(events::stage_started("scan", "synth.range_scan"));
  EXPECT_TRUE(test::schema_errors(schema(), good).empty())
      << joined(test::schema_errors(schema(), good));
  json unknown = good;
  unknown[field::kEvent] = "stage_begun";
  EXPECT_FALSE(test::schema_errors(schema(), unknown).empty());
  json missing = good;
  missing.erase(field::kType);
  EXPECT_FALSE(test::schema_errors(schema(), missing).empty());
  json wrong_type = good;
  wrong_type[field::kStage] = 3;
  EXPECT_FALSE(test::schema_errors(schema(), wrong_type).empty());
  json extra = good;
  extra["fraction"] = 0.5;
  EXPECT_FALSE(test::schema_errors(schema(), extra).empty());
  json no_time = good;
  no_time.erase(field::kTime);
  EXPECT_FALSE(test::schema_errors(schema(), no_time).empty());
  const json beyond = timed(events::progress("scan", 1.5, ""));
  EXPECT_FALSE(test::schema_errors(schema(), beyond).empty());
  EXPECT_FALSE(
      test::schema_errors(json{{"type", "object"}, {"patternProperties", {}}}, good).empty())
      << "an unsupported keyword is an error, never ignored";
}

TEST(RunEvents, RealRunsEmitOnlyWhatTheSchemaDescribes) {
  test::TempDir dir;
  PointCloud bare;
  bare.points = {{0, 0, 0}, {1, 1, 1}};
  write_point_cloud(dir.file("bare.pcd"), bare);
  TriangleMesh square;
  square.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  square.triangles = {{0, 1, 2}, {0, 2, 3}};
  write_mesh(dir.file("square.obj"), square);
  std::set<std::string> seen;

  // A first run with a run folder, its events also through the monitor (which adds
  // preview_layer), then the same run resumed (cached stages).
  const auto workdir = dir.path() / "run";
  auto layers = std::make_shared<viewer::LayerStore>();
  auto log = std::make_shared<viewer::EventLog>();
  viewer::MonitorFeed feed(workdir, layers, log);
  for (const bool resume : {false, true}) {
    test::RecordedEvents rec;
    RunOptions o;
    o.sinks = {rec.sink()};
    if (!resume) o.sinks.push_back([&feed](const json& e) { feed.record(e); });
    o.workdir = workdir;
    o.keep_intermediate = true;
    o.reuse = resume;
    const RunReport r = run_pipeline(make(kBusy, dir), o);
    ASSERT_TRUE(r.ok) << r.error;
    expect_conform(rec.events, seen);
  }
  std::vector<json> forwarded;
  for (const std::string& text : log->wait_since(0, std::chrono::milliseconds(0))) {
    forwarded.push_back(json::parse(text));
  }
  std::size_t with_layer = 0;
  for (const json& e : forwarded) with_layer += e.contains(field::kPreviewLayer);
  EXPECT_GT(with_layer, 0u);
  expect_conform(forwarded, seen);

  // A stage that fails.
  {
    test::RecordedEvents rec;
    RunOptions o;
    o.sinks = {rec.sink()};
    EXPECT_FALSE(run_pipeline(make(R"(["${d}/missing.pcd", "${d}/x.ply"])", dir), o).ok);
    expect_conform(rec.events, seen);
  }
  // A run cancelled while its delay stage runs.
  {
    test::RecordedEvents rec;
    std::atomic<bool> cancel{false};
    RunOptions o;
    o.cancel = &cancel;
    o.sinks = {rec.sink(), [&cancel](const json& e) {
                 if (events::is(e, events::kStageStarted) && e[field::kStage] == "wait")
                   cancel = true;
               }};
    const RunReport r = run_pipeline(make(R"([
      {"type": "synth.range_scan", "width": 16, "height": 12},
      {"type": "filters.delay", "tag": "wait", "seconds": 30},
      "${d}/never.pcd"])",
                                          dir),
                                     o);
    EXPECT_TRUE(r.cancelled);
    expect_conform(rec.events, seen);
  }
  // Between them the runs showed every kind of event, so every definition was exercised.
  EXPECT_EQ(seen, schema_names());
}

// The front end takes the names from the schema (web/src/run_events.js): every RunEvent.X it
// uses must exist there, and a file that reads run events spells none of them out.
TEST(RunEvents, WebFrontEndUsesOnlyTheSchemasNames) {
  const std::set<std::string> names = schema_names();
  const std::regex use(R"(RunEvent\.([A-Za-z_]+))");
  std::size_t uses = 0;
  for (const auto& entry : std::filesystem::directory_iterator(CLOUDFORGE_WEB_SOURCE_DIR)) {
    if (entry.path().extension() != ".js") continue;
    const std::string file = entry.path().filename().string();
    const std::string text = test::read_bytes(entry.path().string());
    for (auto it = std::sregex_iterator(text.begin(), text.end(), use);
         it != std::sregex_iterator(); ++it) {
      const std::string key = (*it)[1];
      std::string name;
      bool upper = true;
      for (const char c : key) {
        upper = upper && !std::islower(static_cast<unsigned char>(c));
        name += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      }
      EXPECT_TRUE(upper && names.count(name))
          << file << ": RunEvent." << key << " is no event of the schema";
      ++uses;
    }
    if (text.find(".event") == std::string::npos) continue;  // reads no run events
    for (const std::string& n : names) {
      for (const char q : {'\'', '"', '`'}) {
        EXPECT_EQ(text.find(q + n + q), std::string::npos)
            << file << " spells the event name " << n << " (use RunEvent from run_events.js)";
      }
    }
  }
  EXPECT_GT(uses, 0u) << "the monitor reads its event names from RunEvent";
}
