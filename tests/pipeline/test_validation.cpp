// Pipeline validation: every kind of mistake is reported with its JSON path before anything runs.
#include <gtest/gtest.h>

#include "cloudforge/pipeline/pipeline.hpp"

using namespace cloudforge::pipeline;

namespace {

// All problems of `text` joined by newlines (fails the test when it validates).
std::string problems_of(const std::string& text, const PipelineOverrides& o = {}) {
  try {
    parse_pipeline(text, "p.json", StageRegistry::builtin(), o);
  } catch (const PipelineError& e) {
    return e.what();
  }
  ADD_FAILURE() << "validated: " << text;
  return {};
}

bool has(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

}  // namespace

TEST(PipelineValidation, UnknownStageSuggestsTheClosest) {
  const std::string p = problems_of(R"(["in.pcd", {"type": "filters.mrege"}, "out.ply"])");
  EXPECT_TRUE(has(
      p, "p.json: pipeline[1].type: unknown stage 'filters.mrege' (did you mean 'filters.merge'?)"))
      << p;
}

TEST(PipelineValidation, MisspelledParameterSuggestsTheClosest) {
  const std::string p =
      problems_of(R"(["in.pcd", {"type": "filters.delay", "secnds": 1}, "out.ply"])");
  EXPECT_TRUE(has(
      p,
      "pipeline[1].secnds: unknown parameter 'secnds' for filters.delay (did you mean 'seconds'?)"))
      << p;
}

TEST(PipelineValidation, WrongTypeAndOutOfRange) {
  std::string p =
      problems_of(R"(["in.pcd", {"type": "filters.delay", "seconds": "abc"}, "o.ply"])");
  EXPECT_TRUE(has(p, "p.json: pipeline[1].seconds: expected a number in [0, 3600], got \"abc\""))
      << p;
  p = problems_of(R"([{"type": "synth.range_scan", "width": 0}, "o.ply"])");
  EXPECT_TRUE(has(p, "pipeline[0].width: expected an integer in [1, 20000], got 0")) << p;
  p = problems_of(R"([{"type": "synth.range_scan", "width": 2.5}, "o.ply"])");
  EXPECT_TRUE(has(p, "pipeline[0].width: expected an integer")) << p;
  p = problems_of(R"(["in.pcd", {"type": "writers.pcd", "filename": "o.pcd", "encoding": "zip"}])");
  EXPECT_TRUE(has(p, "expected one of ascii, binary, binary_compressed, got \"zip\"")) << p;
}

TEST(PipelineValidation, AllProblemsAreReportedTogether) {
  const std::string p = problems_of(
      R"(["in.pcd", {"type": "filters.delay", "seconds": -1, "x": 1}, {"type": "nope"}])");
  EXPECT_TRUE(has(p, "pipeline[1].seconds")) << p;
  EXPECT_TRUE(has(p, "pipeline[1].x")) << p;
  EXPECT_TRUE(has(p, "pipeline[2].type")) << p;
}

TEST(PipelineValidation, MissingRequiredParameterAndUnknownExtension) {
  std::string p = problems_of(R"([{"type": "readers.pcd"}, "out.ply"])");
  EXPECT_TRUE(has(p, "pipeline[0]: readers.pcd needs the parameter 'filename'")) << p;
  p = problems_of(R"(["scan.las", "out.ply"])");
  EXPECT_TRUE(has(p, "cannot tell the format of 'scan.las'")) << p;
}

TEST(PipelineValidation, UnconnectedAndUnknownInputs) {
  std::string p = problems_of(R"([{"type": "filters.merge"}, "out.ply"])");
  EXPECT_TRUE(has(p, "filters.merge needs an input, but nothing comes before it")) << p;
  p = problems_of(R"(["a.pcd", {"type": "filters.merge", "inputs": ["a", "readers.pcx"]}])");
  EXPECT_TRUE(has(p, "no stage is tagged 'a'")) << p;
  EXPECT_TRUE(has(p, "no stage is tagged 'readers.pcx' (did you mean 'readers.pcd'?)")) << p;
  p = problems_of(R"([{"type": "readers.pcd", "filename": "a.pcd", "inputs": "x"}])");
  EXPECT_TRUE(has(p, "no stage is tagged 'x'")) << p;
}

TEST(PipelineValidation, CyclesAreFound) {
  const std::string p = problems_of(R"([
    {"type": "filters.delay", "tag": "a", "inputs": "b"},
    {"type": "filters.delay", "tag": "b", "inputs": "a"},
    {"type": "writers.ply", "filename": "o.ply", "inputs": "b"}])");
  EXPECT_TRUE(has(p, "the stages a, b depend on each other in a cycle"))
      << p;  // not the writer after it
}

TEST(PipelineValidation, PortTypeMismatch) {
  const std::string p = problems_of(
      R"([{"type": "readers.obj", "filename": "m.obj"}, {"type": "filters.voxel"}, "o.ply"])");
  EXPECT_TRUE(has(p, "filters.voxel takes a point cloud; got a mesh from readers.obj")) << p;
}

TEST(PipelineValidation, TooManyInputsForASingleInputStage) {
  const std::string p = problems_of(R"(["a.pcd", "b.pcd", {"type": "filters.delay"}, "o.ply"])");
  EXPECT_TRUE(has(p, "filters.delay takes 1 input(s) but is given 2")) << p;
}

TEST(PipelineValidation, InvalidJsonNamesLineAndColumn) {
  const std::string p = problems_of("[\n  \"in.pcd\",\n  {\"type\": }\n]");
  EXPECT_TRUE(has(p, "p.json:3:")) << p;
  EXPECT_TRUE(has(p, "invalid JSON")) << p;
}

TEST(PipelineValidation, BareFilenamesBecomeReadersThenWriters) {
  const Pipeline p = parse_pipeline(
      R"(["a.pcd", "b.ply", {"type": "filters.merge"}, "c.ply", "d.xyz"])", "p.json");
  ASSERT_EQ(p.nodes.size(), 5u);
  EXPECT_EQ(p.nodes[0].definition->name, "readers.pcd");
  EXPECT_EQ(p.nodes[1].definition->name, "readers.ply");
  EXPECT_EQ(p.nodes[2].inputs, (std::vector<std::size_t>{0, 1}));  // both readers merged
  EXPECT_EQ(p.nodes[3].definition->name, "writers.ply");
  EXPECT_EQ(p.nodes[4].definition->name, "writers.xyz");
  EXPECT_EQ(p.nodes[4].inputs, (std::vector<std::size_t>{3}));  // writers pass data on
  EXPECT_EQ(p.nodes[1].params.text("as"), "point_cloud");       // "auto" resolved: b.ply is absent
}

TEST(PipelineValidation, TwoFilenamesAreAConversion) {
  const Pipeline p = parse_pipeline(R"(["in.pcd", "out.ply"])", "p.json");
  EXPECT_EQ(p.nodes[0].definition->name, "readers.pcd");
  EXPECT_EQ(p.nodes[1].definition->name, "writers.ply");
  EXPECT_EQ(p.nodes[1].inputs, (std::vector<std::size_t>{0}));
}

TEST(PipelineValidation, SetOverridesVariablesInputAndOutput) {
  PipelineOverrides o;
  o.set = {{"filters.delay.seconds", "0.5"}, {"w.encoding", "ascii"}};
  o.variables = {{"dir", "/tmp/x"}};
  o.input = "scan.pcd";
  const Pipeline p = parse_pipeline(
      R"(["in.pcd", {"type": "filters.delay"}, {"type": "writers.pcd", "tag": "w", "filename": "${dir}/o.pcd"}])",
      "p.json", StageRegistry::builtin(), o);
  EXPECT_EQ(p.nodes[1].params.number("seconds"), 0.5);
  EXPECT_EQ(p.nodes[2].params.text("encoding"), "ascii");
  EXPECT_EQ(p.nodes[2].params.text("filename"), "/tmp/x/o.pcd");
  EXPECT_EQ(p.nodes[0].params.text("filename"), "scan.pcd");

  PipelineOverrides bad;
  bad.set = {
      {"filters.delay.secs", "1"}, {"filters.dely.seconds", "1"}, {"filters.delay.seconds", "x"}};
  const std::string msg = problems_of(R"(["in.pcd", {"type": "filters.delay"}, "o.ply"])", bad);
  EXPECT_TRUE(has(msg,
                  "--set filters.delay.secs=1: stage filters.delay has no parameter 'secs' (did "
                  "you mean 'seconds'?)"))
      << msg;
  EXPECT_TRUE(has(msg, "--set filters.dely.seconds=1: no stage is tagged or typed 'filters.dely'"))
      << msg;
  EXPECT_TRUE(has(msg, "--set filters.delay.seconds=x: expected a number")) << msg;
  PipelineOverrides unknown_var;
  EXPECT_TRUE(
      has(problems_of(R"(["${nope}.pcd", "o.ply"])", unknown_var), "unknown variable ${nope}"));
}

TEST(PipelineValidation, OrderIsTopologicalAndStableForDags) {
  const Pipeline p = parse_pipeline(R"([
    {"type": "writers.ply", "filename": "o.ply", "inputs": "m"},
    {"type": "filters.merge", "tag": "m", "inputs": ["a", "b"]},
    {"type": "readers.pcd", "tag": "a", "filename": "a.pcd"},
    {"type": "readers.pcd", "tag": "b", "filename": "b.pcd"}])",
                                    "p.json");
  EXPECT_EQ(p.order, (std::vector<std::size_t>{2, 3, 1, 0}));
}

TEST(PipelineValidation, EveryRegisteredStageHasACompleteSchema) {
  for (const StageDefinition* s : StageRegistry::builtin().all()) {
    SCOPED_TRACE(s->name);
    EXPECT_FALSE(s->description.empty());
    EXPECT_TRUE(s->run != nullptr);
    for (const ParamSpec& p : s->params) {
      EXPECT_FALSE(p.description.empty()) << p.name;
      if (!p.required) {
        EXPECT_FALSE(p.check(p.default_value).has_value()) << p.name << " default invalid";
      }
    }
  }
}

// The editor runs pipelines with relative file names taken against its workspace.
TEST(PipelineValidation, RelativeFileNamesAreTakenAgainstTheBaseFolder) {
  PipelineOverrides o;
  o.base_dir = "/work/space";
  const Pipeline p = parse_pipeline(
      R"(["in.pcd", {"type": "filters.pass_through", "field": "z"}, "/abs/out.ply"])", "p.json",
      StageRegistry::builtin(), o);
  EXPECT_EQ(p.nodes[0].params.text("filename"), "/work/space/in.pcd");
  EXPECT_EQ(p.nodes[1].params.text("field"), "z");  // not a file
  EXPECT_EQ(p.nodes[2].params.text("filename"), "/abs/out.ply");
}
