// StageParams (parameters bound to options fields) and the checks it brings to validation: rigid
// poses, checks across parameters, typed problems.
#include <limits>
#include <numbers>
#include <optional>

#include <gtest/gtest.h>

#include "cloudforge/pipeline/pipeline.hpp"
#include "cloudforge/pipeline/stage_params.hpp"

namespace cloudforge::pipeline {
namespace {

using json = nlohmann::json;

enum class Shade { Light, Dark };
constexpr NamedValue<Shade> kShadeNames[] = {{Shade::Light, "light"}, {Shade::Dark, "dark"}};

struct Inner {
  std::size_t k = 4;
};
struct ToyOptions {
  float size = 0.01f;
  double low = -std::numeric_limits<double>::infinity();
  std::size_t count = 7;
  std::optional<std::size_t> start;
  Shade shade = Shade::Dark;
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  Inner inner;
};

StageParams<ToyOptions> toy() {
  StageParams<ToyOptions> p;
  p.add("size", &ToyOptions::size, "m", "Size").above(0);
  p.add("low", &ToyOptions::low, "", "Low end");
  p.add("count", &ToyOptions::count, "points", "How many");
  p.add("start", &ToyOptions::start, "", "First index (-1: none)");
  p.add("shade", &ToyOptions::shade, kShadeNames, "Which shade");
  p.add("pose", &ToyOptions::pose, "", "A rigid pose");
  p.add_at(
      "k", [](ToyOptions& o) -> std::size_t& { return o.inner.k; }, "points", "Nested");
  return p;
}

const ParamSpec& spec(const StageParams<ToyOptions>& p, const std::string& name) {
  for (const ParamSpec& s : p.specs()) {
    if (s.name == name) return s;
  }
  throw std::out_of_range(name);
}

TEST(StageParams, DeclarationsTakeTheirTypeAndDefaultFromTheField) {
  const auto p = toy();
  EXPECT_EQ(spec(p, "size").type, ParamType::Number);
  EXPECT_EQ(spec(p, "size").default_value.dump(), "0.01");  // the float's shortest digits
  EXPECT_EQ(spec(p, "low").default_value.get<double>(), std::numeric_limits<double>::lowest());
  EXPECT_EQ(spec(p, "count").type, ParamType::Integer);
  EXPECT_EQ(spec(p, "count").default_value, 7);
  EXPECT_EQ(spec(p, "count").min, 0.0);  // unsigned: >= 0 without saying so
  EXPECT_EQ(spec(p, "start").default_value, -1);
  EXPECT_EQ(spec(p, "start").min, -1.0);
  EXPECT_EQ(spec(p, "shade").type, ParamType::Choice);
  EXPECT_EQ(spec(p, "shade").choices, (std::vector<std::string>{"light", "dark"}));
  EXPECT_EQ(spec(p, "shade").default_value, "dark");
  EXPECT_EQ(spec(p, "pose").type, ParamType::Matrix4);
  EXPECT_EQ(spec(p, "k").default_value, 4);
  EXPECT_EQ(spec(p, "size").min, 0.0);
  EXPECT_TRUE(spec(p, "size").min_exclusive);
}

TEST(StageParams, FillWritesEveryGivenValueIntoItsField) {
  const auto p = toy();
  const ToyOptions o = p.fill(json{{"size", 0.5},
                                   {"count", 3},
                                   {"start", 2},
                                   {"shade", "light"},
                                   {"k", 9},
                                   {"pose", {0, -1, 0, 1, 1, 0, 0, 2, 0, 0, 1, 3, 0, 0, 0, 1}}});
  EXPECT_EQ(o.size, 0.5f);
  EXPECT_EQ(o.count, 3u);
  EXPECT_EQ(o.start, std::optional<std::size_t>(2));
  EXPECT_EQ(o.shade, Shade::Light);
  EXPECT_EQ(o.inner.k, 9u);
  EXPECT_TRUE(o.pose.translation().isApprox(Eigen::Vector3f(1, 2, 3)));
  EXPECT_TRUE(o.pose.linear().isApprox(
      Eigen::AngleAxisf(std::numbers::pi_v<float> / 2, Eigen::Vector3f::UnitZ()).matrix()));
  EXPECT_EQ(p.fill(json{{"start", -1}}).start, std::nullopt);
  EXPECT_EQ(p.fill(json::object()).low, -std::numeric_limits<double>::infinity());  // untouched
}

TEST(StageParams, ADefaultWithoutANameIsADeclarationError) {
  StageParams<ToyOptions> p(ToyOptions{.shade = static_cast<Shade>(5)});
  EXPECT_THROW(p.add("shade", &ToyOptions::shade, kShadeNames, "Which shade"), InvalidArgument);
}

TEST(RigidPose, OrthonormalWithinTheToleranceProperAndAffine) {
  EXPECT_FALSE(not_rigid({1, 0, 0, 5, 0, 1, 0, 6, 0, 0, 1, 7, 0, 0, 0, 1}));
  EXPECT_TRUE(not_rigid({1.001, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}));  // scaled
  EXPECT_TRUE(not_rigid({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1}));     // mirrored
  EXPECT_TRUE(not_rigid({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 1e-9, 1}));   // projective
}

// The problems of validating `text`.
std::vector<Problem> problems_of(const std::string& text, const PipelineOverrides& o = {}) {
  try {
    parse_pipeline(text, "p.json", StageRegistry::builtin(), o);
  } catch (const PipelineError& e) {
    return e.problems();
  }
  ADD_FAILURE() << "validated: " << text;
  return {};
}

const std::string kScan = R"({"type": "synth.range_scan", "width": 8, "height": 6})";

TEST(StageValidation, ANonRigidCropPoseIsRefusedBeforeAnythingRuns) {
  const auto p = problems_of("[" + kScan +
                             R"(, {"type": "filters.crop", "pose": [2,0,0,0, 0,1,0,0, 0,0,1,0,
                                  0,0,0,1]}])");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].where, "pipeline[1].pose");
  EXPECT_EQ(p[0].stage, "filters.crop");
  EXPECT_EQ(p[0].stage_index, 1u);
  EXPECT_EQ(p[0].param, "pose");
  EXPECT_NE(p[0].message.find("expected a rigid transform"), std::string::npos) << p[0].message;
}

TEST(StageValidation, ChecksAcrossParametersNameTheParameter) {
  const std::pair<std::string, std::string> cases[] = {
      {R"({"type": "filters.crop", "min": [0, 0, 0], "max": [1, -1, 1]})", "min"},
      {R"({"type": "filters.crop_prism", "polygon": [[0,0,0],[1,0,0],[0,1,0]],
           "height_min": 2, "height_max": 1})",
       "height_min"},
      {R"({"type": "filters.pass_through", "min": 3, "max": 2})", "min"},
      {R"({"type": "filters.median_depth", "window": 4})", "window"},
      {R"({"type": "filters.bilateral_depth", "window": 6})", "window"},
      {R"({"type": "filters.fill_holes", "fx": 500})", "fx"},
      {R"({"type": "features.normals", "k": 0, "radius": 0})", "k"},
      {R"({"type": "features.fpfh", "k": 0, "radius": 0})", "k"},
  };
  for (const auto& [stage, param] : cases) {
    const auto p = problems_of("[" + kScan + ", " + stage + "]");
    ASSERT_EQ(p.size(), 1u) << stage;
    EXPECT_EQ(p[0].param, param) << stage;
    EXPECT_EQ(p[0].where, "pipeline[1]." + param) << stage;
  }
  const auto view = problems_of(R"([{"type": "synth.range_scan", "view": 3, "views": 3}])");
  ASSERT_EQ(view.size(), 1u);
  EXPECT_EQ(view[0].text(), "p.json: pipeline[0].view: view must be < views (3)");
}

TEST(StageValidation, AnOverrideProblemCarriesTheTextGiven) {
  PipelineOverrides o;
  o.set = {{"filters.voxel.voxel_size", "abc"}};
  const auto p = problems_of("[" + kScan + R"(, {"type": "filters.voxel"}])", o);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_TRUE(p[0].from_override());
  EXPECT_EQ(p[0].where, "--set filters.voxel.voxel_size=abc");
  EXPECT_EQ(p[0].param, "voxel_size");
  EXPECT_EQ(p[0].value, "abc");
  EXPECT_EQ(p[0].stage, "filters.voxel");
}

TEST(StageValidation, AProblemAcrossParametersIsPlacedAtTheOneGiven) {
  PipelineOverrides o;
  o.set = {{"filters.crop.max", "-2,0,0"}};
  const auto p = problems_of("[" + kScan + R"(, {"type": "filters.crop"}])", o);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].param, "max");
  EXPECT_TRUE(p[0].from_override());  // so the CLI reports a usage error naming --max
  const auto fy = problems_of("[" + kScan + R"(, {"type": "filters.fill_holes", "fy": 500}])");
  ASSERT_EQ(fy.size(), 1u);
  EXPECT_EQ(fy[0].where, "pipeline[1].fy");
}

TEST(StageValidation, FloatFieldsRefuseWhatAFloatCannotHold) {
  for (const char* stage : {R"({"type": "filters.voxel", "voxel_size": 1e39})",
                            R"({"type": "filters.voxel", "voxel_size": 1e-50})",
                            R"({"type": "filters.crop", "max": [1e39, 1, 1]})"}) {
    const auto p = problems_of("[" + kScan + ", " + std::string(stage) + "]");
    ASSERT_EQ(p.size(), 1u) << stage;
    EXPECT_NE(p[0].message.find("single precision"), std::string::npos) << p[0].message;
  }
}

TEST(StageValidation, OverridesNameEachStageParameterOnce) {
  const std::string two =
      "[" + kScan + R"(, {"type": "filters.delay"}, {"type": "filters.delay"}])";
  PipelineOverrides by_type;
  by_type.set = {{"filters.delay.seconds", "0"}};
  const auto p = problems_of(two, by_type);  // a type two stages have names neither
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].message.find("several stages are filters.delay"), std::string::npos);
  PipelineOverrides twice;
  twice.set = {{"s.views", "10"}, {"synth.range_scan.views", "2"}};
  const auto q =
      problems_of(R"([{"type": "synth.range_scan", "tag": "s", "width": 8, "height": 6}])", twice);
  ASSERT_EQ(q.size(), 1u);
  EXPECT_NE(q[0].message.find("already set by an earlier --set s.views=10"), std::string::npos)
      << q[0].message;
}

TEST(StageValidation, AValueTheStageIgnoresIsANoteNotAProblem) {
  const Pipeline p = parse_pipeline("[" + kScan + R"(, {"type": "features.normals",
      "viewpoint": [0, 0, 10], "mst_k": 20}, "out.pcd"])",
                                    "p.json");
  std::vector<std::string> notes;
  for (const Problem& w : p.warnings) notes.push_back(w.where + ": " + w.message);
  EXPECT_EQ(notes, (std::vector<std::string>{
                       "pipeline[1].viewpoint: is ignored while use_sensor_pose is true (set it "
                       "false to use it)",
                       "pipeline[1].mst_k: is used only with orient=mst"}));
  const Pipeline used = parse_pipeline("[" + kScan + R"(, {"type": "features.normals",
      "viewpoint": [0, 0, 10], "use_sensor_pose": false}, "out.pcd"])",
                                       "p.json");
  EXPECT_TRUE(used.warnings.empty());
}

}  // namespace
}  // namespace cloudforge::pipeline
