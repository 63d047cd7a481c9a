// Operations on shifted clouds (PointCloud::origin): merge, transforms and filters work in true
// coordinates, exactly to a micrometre where float32 of the true coordinates loses centimetres.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "cloudforge/core/concatenate.hpp"
#include "cloudforge/core/transform.hpp"
#include "cloudforge/filters/crop.hpp"
#include "cloudforge/filters/pass_through.hpp"
#include "cloudforge/filters/voxel_grid.hpp"
#include "cloudforge/stats/cloud_summary.hpp"

using namespace cloudforge;

namespace {

std::vector<Eigen::Vector3d> survey_points(double x0, double y0, int n) {
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < n; ++i) {
    p.push_back({x0 + 0.0013 * i, y0 + 0.0071 * (i % 11), 0.25 + 0.0029 * (i % 5)});
  }
  return p;
}

PointCloud shifted(const std::vector<Eigen::Vector3d>& truth, const Eigen::Vector3d& origin) {
  PointCloud c;
  c.origin = origin;
  for (const auto& p : truth) c.points.push_back((p - origin).cast<float>());
  c.set_unorganized();
  return c;
}

Eigen::Vector3d true_point(const PointCloud& c, std::size_t i) {
  return c.origin + c.points[i].cast<double>();
}

}  // namespace

TEST(GlobalShiftOps, MergeReexpressesIntoTheFirstOrigin) {
  const auto a = survey_points(500000.123, 4100000.456, 50);
  const auto b = survey_points(500000.321, 4100000.654, 50);
  const PointCloud ca = shifted(a, {500000, 4100000, 0});
  // The second file's first point was elsewhere: another origin, 1 km away on x and y.
  const PointCloud cb = shifted(b, {501000, 4101000, 0});
  const PointCloud* both[] = {&ca, &cb};
  const PointCloud m = concatenate(both);
  ASSERT_EQ(m.size(), 100u);
  EXPECT_EQ(m.origin, ca.origin);
  for (std::size_t i = 0; i < 50; ++i) {
    EXPECT_LT((true_point(m, i) - true_point(ca, i)).lpNorm<Eigen::Infinity>(), 1e-6);
    EXPECT_LT((true_point(m, 50 + i) - true_point(cb, i)).lpNorm<Eigen::Infinity>(), 1e-6);
  }
}

TEST(GlobalShiftOps, MergeOfSmallCloudsIsUnchanged) {
  PointCloud a, b;
  a.points = {{1.5f, 2.5f, 3.5f}};
  b.points = {{0.1f, 0.2f, 0.3f}};
  a.set_unorganized();
  b.set_unorganized();
  const PointCloud* both[] = {&a, &b};
  const PointCloud m = concatenate(both);
  EXPECT_FALSE(m.has_origin());
  EXPECT_EQ(m.points[1], b.points[0]);
}

TEST(GlobalShiftOps, RigidTransformActsOnTrueCoordinatesInDouble) {
  const auto truth = survey_points(500000.123, 4100000.456, 80);
  PointCloud c = shifted(truth, {500000, 4100000, 0});
  c.normals.assign(c.size(), Eigen::Vector3f::UnitX());
  RigidTransform t = RigidTransform::Identity();
  t.rotate(Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 0.1, 1.0).normalized()));
  t.pretranslate(Eigen::Vector3d(12.5, -7.25, 3.0));
  transform_in_place(c, t);
  double worst = 0.0, worst_float = 0.0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const Eigen::Vector3d expected = t * truth[i];
    worst = std::max(worst, (true_point(c, i) - expected).lpNorm<Eigen::Infinity>());
    // The same transform on float32 true coordinates, as without the shift.
    const Eigen::Vector3f f = t.cast<float>() * truth[i].cast<float>();
    worst_float = std::max(worst_float, (f.cast<double>() - expected).lpNorm<Eigen::Infinity>());
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(worst_float, 0.01);
  // The origin moves with the cloud (whole metres) and the points stay small.
  EXPECT_EQ(c.origin, c.origin.array().round().matrix());
  EXPECT_LT(c.points[0].cwiseAbs().maxCoeff(), 1.5f);
  EXPECT_NEAR((c.normals[0].cast<double>() - t.rotation() * Eigen::Vector3d::UnitX()).norm(), 0,
              1e-6);
}

TEST(GlobalShiftOps, LargeTranslationOfASmallCloudShiftsIt) {
  PointCloud c;
  c.points = {{0.123f, 0.456f, 0.5f}};
  c.set_unorganized();
  RigidTransform t = RigidTransform::Identity();
  t.translation() = Eigen::Vector3d(500000, 4100000, 0);
  transform_in_place(c, t);
  EXPECT_EQ(c.origin, Eigen::Vector3d(500000, 4100000, 0));
  EXPECT_EQ(c.points[0], Eigen::Vector3f(0.123f, 0.456f, 0.5f));
}

TEST(GlobalShiftOps, SummaryAndFiltersUseTrueCoordinates) {
  const auto truth = survey_points(500000.123, 4100000.456, 100);
  const PointCloud c = shifted(truth, {500000, 4100000, 0});
  const CloudSummary s = summarize(c, {.spacing_samples = 0});
  EXPECT_NEAR(s.min.x(), 500000.123, 1e-6);
  EXPECT_NEAR(s.min.y(), 4100000.456, 1e-6);

  // Pass-through limits and crop boxes are given in the file's (true) coordinates.
  const PointCloud kept =
      pass_through(c, {.field = "x", .min = 500000.123 + 0.0013 * 9.5, .max = 1e7});
  EXPECT_EQ(kept.size(), 90u);
  EXPECT_EQ(kept.origin, c.origin);
  CropBoxOptions box;
  box.min = Eigen::Vector3f(500000.0f, 4100000.0f, 0.0f);
  box.max = Eigen::Vector3f(500000.25f, 4100001.0f, 1.0f);  // exact floats
  const PointCloud cropped = crop_box(c, box);
  EXPECT_EQ(cropped.size(), 98u);  // x = 500000.123 + 0.0013 i <= 500000.25: i < 98
  EXPECT_EQ(cropped.origin, c.origin);
}

TEST(GlobalShiftOps, FiltersThatBuildNewCloudsKeepTheOrigin) {
  const auto truth = survey_points(500000.123, 4100000.456, 100);
  const PointCloud c = shifted(truth, {500000, 4100000, 0});
  const PointCloud v = voxel_downsample(c, {.voxel_size = 0.05f});
  EXPECT_EQ(v.origin, c.origin);
  // An explicit lattice origin is in true coordinates: with 0.3 m voxels from (500000, 4100000,
  // 0) every point (x 500000.123..500000.252, y 4100000.456..4100000.527, z 0.25..0.262) is in
  // one voxel; anchored at 500000 in the stored coordinates the lattice would cut them in four.
  const PointCloud one = voxel_downsample(
      c, {.voxel_size = 0.3f, .origin = Eigen::Vector3f(500000.0f, 4100000.0f, 0.0f)});
  EXPECT_EQ(one.size(), 1u);
  std::vector<std::size_t> idx = {3, 7};
  const PointCloud sel = c.select(idx);
  EXPECT_EQ(sel.origin, c.origin);
  EXPECT_EQ(true_point(sel, 1), true_point(c, 7));
}
