// Hardening of the pipeline front end and executor (issue 11): bounded nesting, positioned
// number errors, short messages, exact cycles, file checks, formats that agree with stage types,
// meshes that keep their faces, merge by union, full reports of cached stages.
#include <cmath>
#include <filesystem>
#include <mutex>

#include <gtest/gtest.h>

#include "cloudforge/core/concatenate.hpp"
#include "cloudforge/io/obj/obj.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "cloudforge/io/ply/ply.hpp"
#include "cloudforge/pipeline/events.hpp"
#include "cloudforge/pipeline/executor.hpp"
#include "pipeline/recorded_events.hpp"
#include "support/shapes.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;
using namespace cloudforge::pipeline;
using nlohmann::json;

namespace {

std::vector<std::string> problems_of(const std::string& text, const PipelineOverrides& o = {}) {
  try {
    parse_pipeline(text, "p.json", StageRegistry::builtin(), o);
  } catch (const PipelineError& e) {
    std::vector<std::string> lines;
    for (const Problem& p : e.problems()) lines.push_back(p.text());
    return lines;
  }
  ADD_FAILURE() << "validated: " << text.substr(0, 200);
  return {};
}

std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

bool has(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

PipelineOverrides dir_var(const test::TempDir& dir) {
  PipelineOverrides o;
  o.variables = {{"d", dir.path().string()}};
  return o;
}

using Recorded = test::RecordedEvents;

}  // namespace

TEST(PipelineHardening, DeepNestingIsRefusedWithItsPosition) {
  const std::string deep = std::string(20000, '[') + std::string(20000, ']');
  const std::string p = joined(problems_of(deep));
  EXPECT_TRUE(has(p, "p.json:1:65: JSON nesting deeper than 64 levels at byte 64")) << p;
  // Inside a stage's parameters, and inside strings it is not nesting at all.
  const std::string in_param = R"(["a.pcd", {"type": "filters.delay", "seconds": )" +
                               std::string(5000, '[') + std::string(5000, ']') + "}]";
  EXPECT_TRUE(has(joined(problems_of(in_param)), "nesting deeper than 64"))
      << joined(problems_of(in_param));
  const std::string in_string = R"(["a.pcd", {"type": "filters.delay", "seconds": ")" +
                                std::string(5000, '[') + R"("}, "o.ply"])";
  const std::string s = joined(problems_of(in_string));
  EXPECT_TRUE(has(s, "pipeline[1].seconds: expected a number")) << s;
  // --set values are bounded the same way.
  PipelineOverrides o;
  o.set = {{"filters.crop_prism.polygon", std::string(100000, '[')}};
  const std::string set =
      joined(problems_of(R"(["a.pcd", {"type": "filters.crop_prism"}, "o.ply"])", o));
  EXPECT_TRUE(has(set, "--set filters.crop_prism.polygon=")) << set.substr(0, 400);
}

TEST(PipelineHardening, NumberOverflowNamesFileLineAndExpectation) {
  const std::string p =
      joined(problems_of("[\"a.pcd\",\n {\"type\": \"filters.delay\", \"seconds\": 1e400}]"));
  EXPECT_TRUE(has(p, "p.json:2:")) << p;
  EXPECT_TRUE(has(p, "number overflow")) << p;
  EXPECT_TRUE(has(p, "expected a number within")) << p;
  EXPECT_FALSE(has(p, "[json.exception")) << p;
}

TEST(PipelineHardening, LongValuesAreClippedInMessages) {
  const std::string huge(20000, 'x');
  const auto problems =
      problems_of("[\"a.pcd\", {\"type\": \"" + huge + "\", \"" + huge + "\": \"" + huge +
                  "\"}, {\"type\": \"filters.delay\", \"seconds\": \"" + huge + "\", \"tag\": [\"" +
                  huge + "\"]}, \"o.ply\"]");
  ASSERT_FALSE(problems.empty());
  for (const std::string& line : problems) {
    EXPECT_LT(line.size(), 600u) << line.substr(0, 200);
  }
  EXPECT_TRUE(has(joined(problems), "xxx...")) << joined(problems).substr(0, 400);
}

TEST(PipelineHardening, CycleNamesExactlyItsStages) {
  const auto p = joined(problems_of(R"([
    {"type": "synth.range_scan", "tag": "scan"},
    {"type": "filters.merge", "tag": "a", "inputs": ["scan", "c"]},
    {"type": "filters.delay", "tag": "b", "inputs": "a"},
    {"type": "filters.delay", "tag": "c", "inputs": "b"},
    {"type": "filters.delay", "tag": "after", "inputs": "c"},
    {"type": "writers.ply", "filename": "o.ply", "inputs": "after"}])"));
  EXPECT_TRUE(has(p, "inputs: the stages a, b, c depend on each other in a cycle")) << p;
  EXPECT_FALSE(has(p, "after")) << p;
  EXPECT_FALSE(has(p, "writers.ply")) << p;
}

TEST(PipelineHardening, RepeatedSetIsAnError) {
  PipelineOverrides o;
  o.set = {{"filters.delay.seconds", "1"}, {"filters.delay.seconds", "2"}};
  try {
    parse_pipeline(R"(["a.pcd", {"type": "filters.delay"}, "o.ply"])", "p.json",
                   StageRegistry::builtin(), o);
    FAIL() << "validated";
  } catch (const PipelineError& e) {
    EXPECT_TRUE(has(e.what(),
                    "--set filters.delay.seconds=2: seconds is already set by an earlier --set "
                    "filters.delay.seconds=1"))
        << e.what();
    EXPECT_TRUE(e.usage());  // only command-line problems: the CLI exits 2
  }
}

TEST(PipelineHardening, StageTypeAndFileFormatMustAgree) {
  const auto p = joined(problems_of(
      R"([{"type": "readers.pcd", "filename": "tri.obj"}, {"type": "writers.ply", "filename": "out.xyz"}])"));
  EXPECT_TRUE(has(p,
                  "pipeline[0].filename: readers.pcd reads .pcd files, but 'tri.obj' is .obj "
                  "(use readers.obj, or readers.auto to choose by extension)"))
      << p;
  EXPECT_TRUE(has(p,
                  "pipeline[1].filename: writers.ply writes .ply files, but 'out.xyz' is .xyz "
                  "(use writers.xyz, or writers.auto to choose by extension)"))
      << p;
  const Pipeline ok = parse_pipeline(
      R"([{"type": "readers.auto", "filename": "a.pcd"}, {"type": "writers.auto", "filename": "b.xyz"}])",
      "p.json");
  EXPECT_EQ(ok.nodes[1].definition->name, "writers.auto");
  EXPECT_TRUE(
      has(joined(problems_of(R"(["a.pcd", {"type": "writers.auto", "filename": "b.las"}])")),
          "cannot tell the format of 'b.las'"));
}

TEST(PipelineHardening, CloudStagesRefuseMeshesAtValidationWithTheWayOut) {
  auto p =
      joined(problems_of(R"(["tri.obj", {"type": "filters.voxel", "voxel_size": 0.1}, "o.ply"])"));
  EXPECT_TRUE(
      has(p,
          "pipeline[1]: filters.voxel takes a point cloud; got a mesh from readers.obj: use "
          "mesh.to_points to drop the faces"))
      << p;
  p = joined(problems_of(R"(["tri.obj", "o.pcd"])"));
  EXPECT_TRUE(has(p, "writers.pcd takes a point cloud; got a mesh from readers.obj")) << p;
  p = joined(problems_of(R"(["tri.obj", {"type": "writers.auto", "filename": "o.xyz"}])"));
  EXPECT_TRUE(has(p, "writers.auto takes a point cloud; got a mesh")) << p;
  p = joined(problems_of(R"(["tri.obj", "scan.pcd", {"type": "filters.merge"}, "o.ply"])"));
  EXPECT_TRUE(has(p, "filters.merge takes point clouds or meshes, not both")) << p;
  const Pipeline ok = parse_pipeline(
      R"(["tri.obj", {"type": "mesh.to_points"}, {"type": "filters.voxel", "voxel_size": 0.1}, "o.pcd"])",
      "p.json");
  EXPECT_EQ(ok.nodes[1].output, kPointCloud);
}

TEST(PipelineHardening, InputAndOutputOverridesRetypeFilenameStages) {
  PipelineOverrides o;
  o.input = "tri.obj";
  o.output = "t.ply";
  const Pipeline p =
      parse_pipeline(R"(["input.pcd", "output.xyz"])", "convert.json", StageRegistry::builtin(), o);
  EXPECT_EQ(p.nodes[0].definition->name, "readers.obj");
  EXPECT_EQ(p.nodes[0].output, kMesh);
  EXPECT_EQ(p.nodes[1].definition->name, "writers.ply");
  EXPECT_EQ(p.nodes[1].output, kMesh);
}

TEST(PipelineHardening, MeshesKeepTheirFacesThroughTransformNormalsAndMerge) {
  test::TempDir dir;
  write_obj(dir.file("tri.obj"), test::unit_square_mesh());
  const Pipeline p = parse_pipeline(R"([
    {"type": "readers.auto", "tag": "a", "filename": "${d}/tri.obj"},
    {"type": "filters.transform", "tag": "moved", "matrix": [1,0,0,5, 0,1,0,0, 0,0,1,0, 0,0,0,1]},
    {"type": "features.normals", "tag": "n", "k": 4, "orient": "direction"},
    {"type": "writers.ply", "tag": "w1", "filename": "${d}/moved.ply"},
    {"type": "filters.merge", "inputs": ["a", "n"]},
    {"type": "writers.auto", "filename": "${d}/both.obj"}])",
                                    "p.json", StageRegistry::builtin(), dir_var(dir));
  const RunReport r = run_pipeline(p);
  ASSERT_TRUE(r.ok) << r.error;
  const TriangleMesh moved = read_ply_mesh(dir.file("moved.ply"));
  ASSERT_EQ(moved.triangles.size(), 2u);
  EXPECT_FLOAT_EQ(moved.vertices[1].x(), 6.0f);
  ASSERT_EQ(moved.vertex_normals.size(), 4u);
  EXPECT_NEAR(moved.vertex_normals[0].z(), 1.0f, 1e-5f);
  const TriangleMesh both = read_obj(dir.file("both.obj"));
  EXPECT_EQ(both.vertices.size(), 8u);
  ASSERT_EQ(both.triangles.size(), 4u);
  EXPECT_EQ(both.triangles[2], (Triangle{4, 5, 6}));  // the second mesh's faces re-indexed
}

TEST(PipelineHardening, PlyReadersKeepFacesUnlessAskedForPoints) {
  test::TempDir dir;
  write_ply(dir.file("tri.ply"), test::unit_square_mesh());
  PipelineOverrides o = dir_var(dir);
  EXPECT_EQ(parse_pipeline(R"(["${d}/tri.ply", "o.ply"])", "p.json", StageRegistry::builtin(), o)
                .nodes[0]
                .output,
            kMesh);
  const Pipeline points = parse_pipeline(
      R"([{"type": "readers.ply", "filename": "${d}/tri.ply", "as": "point_cloud"}, "o.pcd"])",
      "p.json", StageRegistry::builtin(), o);
  EXPECT_EQ(points.nodes[0].output, kPointCloud);
}

TEST(PipelineHardening, MergeKeepsTheUnionOfAttributes) {
  PointCloud a, b;
  a.points = {{0, 0, 0}, {1, 0, 0}};
  a.intensity = {5, 6};
  b.points = {{2, 0, 0}};
  b.extra.add("label", ScalarType::UInt32, 1, 1).set(0, 0, 7);
  b.extra.add("score", ScalarType::Float32, 1, 1).set(0, 0, 0.5);
  const PointCloud* both[] = {&a, &b};
  const MergeResult r = merge_clouds(both);
  ASSERT_EQ(r.cloud.size(), 3u);
  ASSERT_EQ(r.cloud.intensity.size(), 3u);
  EXPECT_EQ(r.cloud.intensity[1], 6.0f);
  EXPECT_TRUE(std::isnan(r.cloud.intensity[2]));
  const Attribute* label = r.cloud.extra.find("label");
  ASSERT_NE(label, nullptr);
  EXPECT_EQ(label->get(0), 0.0);
  EXPECT_EQ(label->get(2), 7.0);
  const Attribute* score = r.cloud.extra.find("score");
  ASSERT_NE(score, nullptr);
  EXPECT_TRUE(std::isnan(score->get(1)));
  EXPECT_EQ(r.notes.size(), 3u);  // intensity, label and score were each filled for one input
  EXPECT_TRUE(has(joined(r.notes), "label: filled with 0 for 1 input(s)")) << joined(r.notes);
}

TEST(PipelineHardening, MergeStageWarnsAboutFilledAttributes) {
  test::TempDir dir;
  Recorded rec;
  RunOptions o;
  o.sinks = {rec.sink()};
  // The scan has intensity and an `object` label; a transform of a mesh-free cloud keeps them, a
  // PCD reader of a bare-xyz file has neither.
  PointCloud bare;
  bare.points = {{0, 0, 0}, {1, 1, 1}};
  write_pcd(dir.file("bare.pcd"), bare);
  const RunReport r = run_pipeline(parse_pipeline(R"([
    {"type": "synth.range_scan", "tag": "scan", "width": 16, "height": 12},
    {"type": "readers.pcd", "tag": "bare", "filename": "${d}/bare.pcd"},
    {"type": "filters.merge", "inputs": ["scan", "bare"]},
    {"type": "writers.pcd", "filename": "${d}/m.pcd"}])",
                                                  "p.json", StageRegistry::builtin(), dir_var(dir)),
                                   o);
  ASSERT_TRUE(r.ok) << r.error;
  const PointCloud m = read_pcd(dir.file("m.pcd"));
  EXPECT_EQ(m.size(), 16u * 12u + 2u);
  EXPECT_TRUE(m.has_intensity());
  EXPECT_TRUE(m.extra.contains("object"));
  std::size_t notes = 0;
  for (const json& e : rec.events)
    notes += events::is(e, events::kWarning) && e.value("stage", "") == "filters.merge";
  EXPECT_GE(notes, 2u);
}

TEST(PipelineHardening, FarthestDefaultStartsAtTheFirstFinitePoint) {
  test::TempDir dir;
  const RunReport r =
      run_pipeline(parse_pipeline(R"([
    {"type": "synth.range_scan", "width": 32, "height": 24},
    {"type": "filters.farthest", "count": 10},
    {"type": "writers.pcd", "filename": "${d}/f.pcd"}])",
                                  "p.json", StageRegistry::builtin(), dir_var(dir)));
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(read_pcd(dir.file("f.pcd")).size(), 10u);
}

TEST(PipelineHardening, FileChecksRefuseClobberingAndMissingFolders) {
  test::TempDir dir;
  auto problems = [&](const std::string& text, const FileChecks& checks) {
    try {
      check_files(parse_pipeline(text, "p.json", StageRegistry::builtin(), dir_var(dir)), checks);
    } catch (const PipelineError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  std::string p = problems(R"(["${d}/a.pcd", {"type": "filters.delay"}, "${d}/./a.pcd"])", {});
  EXPECT_TRUE(has(p, "pipeline[2].filename: '" + dir.file("./a.pcd") +
                         "' is also the input of reader readers.pcd"))
      << p;
  test::write_bytes(dir.file("a.pcd"), "");
  std::filesystem::create_symlink(dir.file("a.pcd"), dir.file("link.pcd"));
  p = problems(R"(["${d}/a.pcd", {"type": "filters.delay"}, "${d}/link.pcd"])", {});
  EXPECT_TRUE(has(p, "link.pcd' is also the input of reader readers.pcd")) << p;
  p = problems(R"(["${d}/a.pcd", "${d}/out.ply"])", {.logs = {{"--events", dir.file("out.ply")}}});
  EXPECT_TRUE(
      has(p, "--events: '" + dir.file("out.ply") + "' is also the output of writer writers.ply"))
      << p;
  p = problems(R"(["${d}/a.pcd", "${d}/typo/out.ply"])", {});
  EXPECT_TRUE(has(p, "does not exist: create it, or run with --mkdir")) << p;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "typo"));
  EXPECT_EQ(problems(R"(["${d}/a.pcd", "${d}/typo/out.ply"])",
                     {.missing_folders = MissingFolders::Allow}),
            "");
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "typo"));
  EXPECT_EQ(problems(R"(["${d}/a.pcd", "${d}/typo/out.ply"])",
                     {.missing_folders = MissingFolders::Create}),
            "");
  EXPECT_TRUE(std::filesystem::is_directory(dir.path() / "typo"));
}

TEST(PipelineHardening, FileChecksRefuseAReadOnlyTargetOrAFolderTargetBeforeTheWork) {
  test::TempDir dir;
  test::write_bytes(dir.file("a.pcd"), "");
  test::write_bytes(dir.file("locked.ply"), "");
  std::filesystem::permissions(dir.file("locked.ply"), std::filesystem::perms::owner_read);
  std::filesystem::create_directory(dir.file("folder.ply"));
  auto problems = [&](const std::string& text) {
    try {
      check_files(parse_pipeline(text, "p.json", StageRegistry::builtin(), dir_var(dir)), {});
    } catch (const PipelineError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  std::string p = problems(R"(["${d}/a.pcd", "${d}/locked.ply"])");
  EXPECT_TRUE(has(p, "locked.ply' is read-only")) << p;
  EXPECT_EQ(problems(R"(["${d}/a.pcd", {"type": "writers.ply", "filename": "${d}/locked.ply",
                         "force": true}])"),
            "");
  p = problems(R"(["${d}/a.pcd", "${d}/folder.ply"])");
  EXPECT_TRUE(has(p, "folder.ply' is a directory")) << p;
}

TEST(PipelineHardening, WritersNeverCreateFolders) {
  test::TempDir dir;
  const RunReport r =
      run_pipeline(parse_pipeline(R"([
    {"type": "synth.range_scan", "width": 8, "height": 6}, "${d}/nope/o.pcd"])",
                                  "p.json", StageRegistry::builtin(), dir_var(dir)));
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(has(r.error, "does not exist")) << r.error;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "nope"));
}

TEST(PipelineHardening, ResumedCachedStagesReportSummaryAndPreview) {
  test::TempDir dir;
  const std::string text = R"([
    {"type": "synth.range_scan", "tag": "scan", "width": 40, "height": 30},
    {"type": "filters.delay", "tag": "slow", "seconds": 0},
    {"type": "writers.pcd", "tag": "w", "filename": "${d}/a.pcd"}])";
  RunOptions o;
  o.workdir = dir.path() / "run";
  ASSERT_TRUE(
      run_pipeline(parse_pipeline(text, "p.json", StageRegistry::builtin(), dir_var(dir)), o).ok);
  Recorded rec;
  o.reuse = true;  // the default, said for the reader
  o.sinks = {rec.sink()};
  const RunReport r =
      run_pipeline(parse_pipeline(text, "p.json", StageRegistry::builtin(), dir_var(dir)), o);
  ASSERT_TRUE(r.ok) << r.error;
  std::size_t finished = 0;
  for (const json& e : rec.events) {
    if (!events::is(e, events::kStageFinished)) continue;
    ++finished;
    EXPECT_EQ(e["status"], "cached") << e.dump();
    ASSERT_TRUE(e["summary"].is_object()) << e.dump();
    EXPECT_EQ(e["summary"]["points"], 40 * 30) << e.dump();
    ASSERT_TRUE(e.contains("preview")) << e.dump();
    EXPECT_TRUE(std::filesystem::exists(e["preview"].get<std::string>())) << e.dump();
  }
  EXPECT_EQ(finished, 3u);
}
