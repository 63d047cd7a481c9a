// Filter stages give exactly what their library functions give, with parameters from JSON.
#include <gtest/gtest.h>

#include "cloudforge/filters/crop.hpp"
#include "cloudforge/filters/outliers.hpp"
#include "cloudforge/filters/voxel_grid.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "cloudforge/pipeline/executor.hpp"
#include "cloudforge/synth/range_scanner.hpp"
#include "stage_run.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;
using namespace cloudforge::pipeline;

TEST(FilterStages, VoxelStageEqualsTheLibraryCall) {
  test::TempDir dir;
  const PointCloud got =
      test::run_stages(R"({"type": "filters.voxel", "voxel_size": 0.05, "mode": "nearest"})", dir);
  PointCloud expected = voxel_downsample(
      test::stage_test_scan(), {.voxel_size = 0.05f, .mode = VoxelMode::NearestToCentroid});
  EXPECT_GT(expected.size(), 100u);
  // The pose went through a PCD VIEWPOINT quaternion: equal up to rounding, the rest exactly.
  EXPECT_TRUE(got.sensor_pose.isApprox(expected.sensor_pose, 1e-6f));
  expected.sensor_pose = got.sensor_pose;
  EXPECT_TRUE(got.identical_to(expected));
}

TEST(FilterStages, OutlierStageEqualsTheLibraryCall) {
  test::TempDir dir;
  const PointCloud got =
      test::run_stages(R"({"type": "filters.statistical_outlier", "k": 8, "std_ratio": 0.5})", dir);
  PointCloud expected =
      statistical_outlier_removal(test::stage_test_scan(), {.k = 8, .std_ratio = 0.5});
  EXPECT_LT(expected.size(), count_finite(test::stage_test_scan()));
  expected.sensor_pose = got.sensor_pose;
  EXPECT_TRUE(got.identical_to(expected));
}

TEST(FilterStages, OrganizedFiltersKeepTheLayout) {
  test::TempDir dir;
  const PointCloud got = test::run_stages(R"({"type": "filters.median_depth", "window": 3})", dir);
  EXPECT_EQ(got.width, 160u);
  EXPECT_EQ(got.height, 120u);
}

TEST(FilterStages, BadFilterParametersAreCaughtBeforeRunning) {
  try {
    parse_pipeline(R"(["a.pcd", {"type": "filters.voxel", "voxel_size": 0}, "b.pcd"])", "t.json");
    FAIL() << "validated";
  } catch (const PipelineError& e) {
    EXPECT_NE(std::string(e.what()).find("pipeline[1].voxel_size: expected a number > 0, got 0"),
              std::string::npos)
        << e.what();
  }
}

TEST(FilterStages, CropPrismStageEqualsTheLibraryCall) {
  // A square around the scan's middle, in the scene's floor plane, extruded 1.5 m up.
  const std::vector<Eigen::Vector3f> square = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  PointCloud expected = crop_prism(test::stage_test_scan(),
                                   {.polygon = square, .height_min = 0.05f, .height_max = 1.5f});
  EXPECT_GT(expected.size(), 100u);
  EXPECT_LT(expected.size(), count_finite(test::stage_test_scan()));
  test::TempDir dir;
  for (const char* polygon : {"[[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]",
                              "[-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0]"}) {
    const PointCloud got =
        test::run_stages(std::string(R"({"type": "filters.crop_prism", "polygon": )") + polygon +
                             R"(, "height_min": 0.05, "height_max": 1.5})",
                         dir);
    expected.sensor_pose = got.sensor_pose;
    EXPECT_TRUE(got.identical_to(expected)) << polygon;
  }
}

TEST(FilterStages, CropPrismNeedsAPolygonOfThreePoints) {
  for (const char* stage :
       {R"({"type": "filters.crop_prism"})",
        R"({"type": "filters.crop_prism", "polygon": [[0, 0, 0], [1, 0, 0]]})",
        R"({"type": "filters.crop_prism", "polygon": [0, 0, 0, 1, 0, 0, 1, 1]})"}) {
    try {
      parse_pipeline(std::string(R"(["a.pcd", )") + stage + R"(, "b.pcd"])", "t.json");
      FAIL() << "validated " << stage;
    } catch (const PipelineError& e) {
      EXPECT_NE(std::string(e.what()).find("polygon"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("at least 3 points"), std::string::npos) << e.what();
    }
  }
}
