// Feature stages give exactly what their library functions give, with parameters from JSON.
#include <cstring>

#include <gtest/gtest.h>

#include "cloudforge/features/boundary.hpp"
#include "cloudforge/features/fpfh.hpp"
#include "cloudforge/features/integral_normals.hpp"
#include "cloudforge/features/normals.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "cloudforge/pipeline/executor.hpp"
#include "cloudforge/pipeline/registry.hpp"
#include "cloudforge/synth/range_scanner.hpp"
#include "stage_run.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;
using namespace cloudforge::pipeline;

namespace {

bool same_bits(const std::vector<Eigen::Vector3f>& a, const std::vector<Eigen::Vector3f>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0;
}

}  // namespace

TEST(NormalsPipelineStages, EveryFeatureStageIsRegisteredAndDocumented) {
  for (const char* name :
       {"features.normals", "features.curvature", "features.fpfh", "features.pfh",
        "features.boundary", "features.integral_normals", "features.principal_curvatures"}) {
    const StageDefinition* s = StageRegistry::builtin().find(name);
    ASSERT_NE(s, nullptr) << name;
    EXPECT_FALSE(s->adds_attributes.empty()) << name;
    for (const ParamSpec& p : s->params) {
      EXPECT_FALSE(p.description.empty()) << name << "." << p.name;
      if (p.type == ParamType::Number || p.type == ParamType::Integer) {
        EXPECT_TRUE(p.min.has_value()) << name << "." << p.name;
      }
    }
  }
}

TEST(NormalsPipelineStages, NormalsThenFpfhEqualTheLibraryCalls) {
  test::TempDir dir;
  const PointCloud got = test::run_stages(
      R"({"type": "features.normals", "k": 12}, {"type": "features.fpfh", "radius": 0.1, "k": 40},
         {"type": "features.boundary", "k": 12})",
      dir);
  PointCloud expected = test::stage_test_scan();
  add_normals(expected, {.neighborhood = Neighborhood::knn(12)});
  add_fpfh(expected, {.neighborhood = Neighborhood::hybrid(40, 0.1f)});
  add_boundary(expected, {.neighborhood = Neighborhood::knn(12)});
  ASSERT_EQ(got.size(), expected.size());
  EXPECT_TRUE(same_bits(got.normals, expected.normals));
  ASSERT_NE(got.extra.find("fpfh"), nullptr);
  EXPECT_TRUE(got.extra.find("fpfh")->bytes == expected.extra.find("fpfh")->bytes);
  EXPECT_TRUE(got.extra.find("curvature")->bytes == expected.extra.find("curvature")->bytes);
  EXPECT_TRUE(got.extra.find("boundary")->bytes == expected.extra.find("boundary")->bytes);
}

TEST(NormalsPipelineStages, IntegralNormalsOnTheScan) {
  test::TempDir dir;
  const PointCloud got = test::run_stages(
      R"({"type": "features.integral_normals", "method": "simple_3d_gradient", "smoothing_size": 4})",
      dir);
  const NormalsResult expected = estimate_integral_normals(
      test::stage_test_scan(),
      {.method = IntegralNormalMethod::Simple3DGradient, .smoothing_size = 4});
  EXPECT_TRUE(same_bits(got.normals, expected.normals));
  EXPECT_LT(expected.invalid, got.size());
}
