// crop_box (oriented) and crop_prism against brute-force tests written independently (rotation
// transposes, a winding-number point-in-polygon test).
#include <cmath>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/filters/crop.hpp"
#include "support/shapes.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

namespace {

// random_cloud with y NaN in every 37th point from 0.
PointCloud cloud_with_nans(std::size_t n, std::uint32_t seed) {
  return test::random_cloud_with_nans(n, seed, 1, 0, 37);
}

Eigen::Matrix3d rotation(double ax, double ay, double az) {
  return (Eigen::AngleAxisd(az, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(ay, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(ax, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// Winding number of a closed 2D polygon around (x, y): nonzero inside (simple polygons).
int winding(const std::vector<Eigen::Vector2d>& poly, double x, double y) {
  int wn = 0;
  for (std::size_t k = 0; k < poly.size(); ++k) {
    const Eigen::Vector2d& a = poly[k];
    const Eigen::Vector2d& b = poly[(k + 1) % poly.size()];
    const double side = (b.x() - a.x()) * (y - a.y()) - (x - a.x()) * (b.y() - a.y());
    if (a.y() <= y) {
      if (b.y() > y && side > 0) ++wn;
    } else if (b.y() <= y && side < 0) {
      --wn;
    }
  }
  return wn;
}

}  // namespace

TEST(CropBox, OrientedBoxMatchesBruteForce) {
  const PointCloud c = cloud_with_nans(30000, 1);
  const Eigen::Matrix3d R = rotation(0.3, -0.5, 1.1);
  const Eigen::Vector3d t(1.0, -2.0, 0.5);
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  pose.linear() = R.cast<float>();
  pose.translation() = t.cast<float>();
  const Eigen::Vector3d lo(-3, -1, -4), hi(2, 5, 1);
  for (const bool negative : {false, true}) {
    const CropBoxOptions o{
        .min = lo.cast<float>(), .max = hi.cast<float>(), .pose = pose, .negative = negative};
    std::vector<std::size_t> want;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!c.points[i].allFinite()) continue;
      const Eigen::Vector3d local = R.transpose() * (c.points[i].cast<double>() - t);
      const bool inside =
          (local.array() >= lo.array()).all() && (local.array() <= hi.array()).all();
      if (inside != negative) want.push_back(i);
    }
    ASSERT_GT(want.size(), 300u);
    EXPECT_EQ(crop_box_indices(c, o), want);
    EXPECT_TRUE(crop_box(c, o).identical_to(c.select(want)));
  }
  // Identity pose: an axis-aligned box.
  const auto aligned = crop_box_indices(c, {.min = {-1, -1, -1}, .max = {1, 1, 1}});
  for (const std::size_t i : aligned) EXPECT_LE(c.points[i].cwiseAbs().maxCoeff(), 1.0f);
}

TEST(CropBox, KeepOrganizedAndBadOptions) {
  PointCloud c = cloud_with_nans(40 * 10, 2);
  c.width = 40;
  c.height = 10;
  const PointCloud out = crop_box(
      c, {.min = {-5, -5, -5}, .max = {5, 5, 5}, .negative = true, .keep_organized = true});
  ASSERT_EQ(out.size(), c.size());
  EXPECT_EQ(out.height, 10u);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const bool outside = c.points[i].allFinite() && c.points[i].cwiseAbs().maxCoeff() > 5;
    if (outside) {
      EXPECT_EQ(out.points[i], c.points[i]);
    } else {
      EXPECT_TRUE(std::isnan(out.points[i].x()));
    }
  }
  EXPECT_EQ(out.intensity, c.intensity);
  auto option_of = [&](const CropBoxOptions& o) -> std::string {
    try {
      crop_box_indices(c, o);
    } catch (const InvalidArgument& e) {
      return e.option();
    }
    return "(no throw)";
  };
  EXPECT_EQ(option_of({.min = {0, 2, 0}, .max = {1, 1, 1}}), "min");
  EXPECT_EQ(option_of({.min = {0, std::nanf(""), 0}}), "min");
  EXPECT_EQ(option_of({.max = {INFINITY, 1, 1}}), "max");
  Eigen::Isometry3f bad = Eigen::Isometry3f::Identity();
  bad.translation().x() = std::nanf("");
  EXPECT_EQ(option_of({.pose = bad}), "pose");
}

TEST(CropPrism, TiltedNonConvexPolygonMatchesBruteForce) {
  const PointCloud c = cloud_with_nans(40000, 3);
  // An L-shaped (non-convex) polygon, counter-clockwise in its own frame, placed on a tilted plane.
  const std::vector<Eigen::Vector2d> shape = {{-6, -6}, {6, -6}, {6, -1}, {0, -1}, {0, 6}, {-6, 6}};
  const Eigen::Matrix3d R = rotation(0.4, 0.2, -0.7);
  const Eigen::Vector3d o(0.5, 1.0, -1.0);
  std::vector<Eigen::Vector3f> polygon;
  for (const auto& v : shape)
    polygon.push_back((o + R * Eigen::Vector3d(v.x(), v.y(), 0)).cast<float>());
  auto brute = [&](double hmin, double hmax, bool negative) {
    std::vector<std::size_t> want;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!c.points[i].allFinite()) continue;
      const Eigen::Vector3d local = R.transpose() * (c.points[i].cast<double>() - o);
      const bool inside =
          local.z() >= hmin && local.z() <= hmax && winding(shape, local.x(), local.y()) != 0;
      if (inside != negative) want.push_back(i);
    }
    return want;
  };
  for (const bool negative : {false, true}) {
    for (const auto& [hmin, hmax] : {std::pair{0.0f, 3.0f}, std::pair{-2.0f, 0.5f}}) {
      const CropPrismOptions opt{
          .polygon = polygon, .height_min = hmin, .height_max = hmax, .negative = negative};
      const auto want = brute(hmin, hmax, negative);
      ASSERT_GT(want.size(), 500u);
      EXPECT_EQ(crop_prism_indices(c, opt), want);
      EXPECT_TRUE(crop_prism(c, opt).identical_to(c.select(want)));
    }
  }
  // Reversing the winding flips the normal: heights change sign.
  const std::vector<Eigen::Vector3f> reversed(polygon.rbegin(), polygon.rend());
  EXPECT_EQ(crop_prism_indices(c, {.polygon = reversed, .height_min = -3, .height_max = 0}),
            brute(0, 3, false));
}

TEST(CropPrism, KeepOrganizedAndBadOptions) {
  PointCloud c = cloud_with_nans(30 * 20, 4);
  c.width = 30;
  c.height = 20;
  const std::vector<Eigen::Vector3f> square = {{-5, -5, 0}, {5, -5, 0}, {5, 5, 0}, {-5, 5, 0}};
  const CropPrismOptions o{
      .polygon = square, .height_min = -2, .height_max = 2, .keep_organized = true};
  const PointCloud out = crop_prism(c, o);
  ASSERT_EQ(out.size(), c.size());
  EXPECT_EQ(out.width, 30u);
  std::size_t kept = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3f& p = c.points[i];
    const bool inside =
        p.allFinite() && std::fabs(p.x()) < 5 && std::fabs(p.y()) < 5 && std::fabs(p.z()) <= 2;
    kept += inside ? 1 : 0;
    EXPECT_EQ(std::isnan(out.points[i].x()), !inside) << i;
  }
  EXPECT_GT(kept, 10u);
  auto option_of = [&](const CropPrismOptions& opt) -> std::string {
    try {
      crop_prism_indices(c, opt);
    } catch (const InvalidArgument& e) {
      return e.option();
    }
    return "(no throw)";
  };
  EXPECT_EQ(option_of({.polygon = {{0, 0, 0}, {1, 0, 0}}}), "polygon");
  EXPECT_EQ(option_of({.polygon = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}}}), "polygon");  // collinear
  EXPECT_EQ(option_of({.polygon = {{0, 0, 0}, {1, 0, 0}, {0, std::nanf(""), 0}}}), "polygon");
  EXPECT_EQ(option_of({.polygon = square, .height_min = 1, .height_max = 0}), "height_min");
}
