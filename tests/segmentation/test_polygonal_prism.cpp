// Polygonal prisms over a table (z = 0) with objects above, beside and below it: given and
// fitted planes, convex hulls of the table's points, a non-convex base, bad input.
#include <cmath>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/segmentation/polygonal_prism.hpp"
#include "scenes.hpp"

namespace cloudforge {
namespace {

// Table points 0 .. 440 (a 21 x 21 grid on [-0.5, 0.5]^2, z = 0), then a box of 100 points
// above the table (z in [0.05, 0.25]), 50 beside it (x > 0.6) and 50 below it (z < -0.05).
struct Scene {
  PointCloud cloud;
  std::vector<std::size_t> above;
};

Scene tabletop() {
  Scene s;
  for (int i = 0; i <= 20; ++i) {
    for (int j = 0; j <= 20; ++j) {
      s.cloud.points.emplace_back(-0.5f + 0.05f * static_cast<float>(i),
                                  -0.5f + 0.05f * static_cast<float>(j), 0.f);
    }
  }
  const std::size_t first = s.cloud.size();
  test::add_ball(s.cloud, {0.1f, -0.2f, 0.15f}, 0.1f, 100, 1);
  for (std::size_t i = first; i < s.cloud.size(); ++i) s.above.push_back(i);
  test::add_ball(s.cloud, {0.8f, 0, 0.15f}, 0.1f, 50, 2);
  test::add_ball(s.cloud, {0, 0, -0.2f}, 0.1f, 50, 3);
  s.cloud.set_unorganized();
  s.cloud.sensor_pose.translation() = Eigen::Vector3f(0, 0, 1);  // looking down on the table
  return s;
}

const std::vector<Eigen::Vector3f> kSquare{
    {-0.5f, -0.5f, 0}, {0.5f, -0.5f, 0}, {0.5f, 0.5f, 0}, {-0.5f, 0.5f, 0}};

TEST(PolygonalPrism, FindsTheObjectAboveTheTable) {
  const Scene s = tabletop();
  const auto r = estimate_polygonal_prism(
      s.cloud, {.polygon = kSquare, .height_min = 0.01, .height_max = 0.5});
  EXPECT_EQ(r.indices, s.above);
  EXPECT_NEAR(r.plane.z(), 1.0, 1e-9);  // fitted, facing the sensor above
  EXPECT_NEAR(r.plane.w(), 0.0, 1e-9);
  // Heights are signed: with the plane flipped, the same object is below it.
  const auto flipped = estimate_polygonal_prism(s.cloud, {.polygon = kSquare,
                                                          .plane = Eigen::Vector4d(0, 0, -2, 0),
                                                          .height_min = -0.5,
                                                          .height_max = -0.01});
  EXPECT_EQ(flipped.indices, s.above);
  EXPECT_NEAR(flipped.plane.z(), -1.0, 1e-12);
}

TEST(PolygonalPrism, TheHullOfTheTablePointsIsTheBase) {
  const Scene s = tabletop();
  const std::vector<Eigen::Vector3f> table(s.cloud.points.begin(), s.cloud.points.begin() + 441);
  const auto r = estimate_polygonal_prism(
      s.cloud, {.polygon = table, .convex_hull = true, .height_min = 0.01, .height_max = 0.5});
  EXPECT_EQ(r.indices, s.above);
  EXPECT_EQ(r.base.size(), 4u);  // the grid's collinear edge points are not hull vertices
  // Including the table itself: heights from 0.
  const auto with_table = estimate_polygonal_prism(
      s.cloud, {.polygon = table, .convex_hull = true, .height_min = 0, .height_max = 0.5});
  EXPECT_GT(with_table.indices.size(), r.indices.size() + 300);  // most table points are inside
}

TEST(PolygonalPrism, ANonConvexBaseExcludesItsNotch) {
  PointCloud cloud;
  cloud.points = {{0.25f, 0.25f, 0.1f}, {0.75f, 0.75f, 0.1f}, {0.75f, 0.25f, 0.1f}};
  cloud.set_unorganized();
  // An L: the unit square without its top-right quarter.
  const std::vector<Eigen::Vector3f> ell{{0, 0, 0},       {1, 0, 0},    {1, 0.5f, 0},
                                         {0.5f, 0.5f, 0}, {0.5f, 1, 0}, {0, 1, 0}};
  const auto r = estimate_polygonal_prism(
      cloud, {.polygon = ell, .plane = Eigen::Vector4d(0, 0, 1, 0), .height_max = 1});
  EXPECT_EQ(r.indices, (std::vector<std::size_t>{0, 2}));
}

TEST(PolygonalPrism, BadInputNamesTheOption) {
  const Scene s = tabletop();
  const auto option_of = [&](const PointCloud& c, const PolygonalPrismOptions& o) {
    try {
      estimate_polygonal_prism(c, o);
    } catch (const InvalidArgument& e) {
      return e.option();
    }
    return std::string("none");
  };
  EXPECT_EQ(option_of(s.cloud, {.polygon = {{0, 0, 0}, {1, 0, 0}}}), "polygon");
  EXPECT_EQ(option_of(s.cloud, {.polygon = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}},
                                .plane = Eigen::Vector4d(0, 0, 1, 0)}),
            "polygon");
  EXPECT_EQ(option_of(s.cloud, {.polygon = {{0, 0, 0}, {1, 0, 0}, {NAN, 0, 0}}}), "polygon");
  EXPECT_EQ(option_of(s.cloud, {.polygon = kSquare, .height_min = 1, .height_max = 0}),
            "height_max");
  EXPECT_EQ(option_of(s.cloud, {.polygon = kSquare, .height_min = NAN}), "height_min");
  EXPECT_EQ(option_of(s.cloud, {.polygon = kSquare, .plane = Eigen::Vector4d(0, 0, 0, 1)}),
            "plane");
  EXPECT_EQ(option_of(PointCloud{}, {.polygon = kSquare}), "cloud");
}

}  // namespace
}  // namespace cloudforge
