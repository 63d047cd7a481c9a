// pass_through on every kind of field against a brute-force scan, negative and keep_organized.
#include <cmath>
#include <functional>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/filters/pass_through.hpp"
#include "support/shapes.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

namespace {

// random_cloud with NaN in every 23rd point's z from 1, and in some intensities, normals and
// histogram values.
PointCloud cloud_with_nans(std::size_t n, std::uint32_t seed) {
  PointCloud c = test::random_cloud_with_nans(n, seed, 2, 1, 23);
  const float nan = std::nanf("");
  for (std::size_t i = 4; i < n; i += 19) c.intensity[i] = nan;
  for (std::size_t i = 6; i < n; i += 29) c.normals[i].y() = nan;
  Attribute* hist = c.extra.find("hist");
  for (std::size_t i = 8; i < n; i += 31) hist->set(i, 2, std::nan(""));
  return c;
}

std::vector<std::size_t> brute_force(const PointCloud& c,
                                     const std::function<double(std::size_t)>& v, double lo,
                                     double hi, bool negative) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!std::isfinite(c.points[i].x()) || !std::isfinite(c.points[i].y()) ||
        !std::isfinite(c.points[i].z())) {
      continue;
    }
    const double x = v(i);
    if (std::isnan(x)) continue;
    const bool inside = lo <= x && x <= hi;
    if (negative ? !inside : inside) out.push_back(i);
  }
  return out;
}

}  // namespace

TEST(PassThrough, EveryFieldKindMatchesBruteForce) {
  const PointCloud c = cloud_with_nans(20000, 1);
  struct Case {
    std::string field;
    std::size_t component;
    double lo, hi;
    std::function<double(std::size_t)> value;
  };
  const Attribute& hist = *c.extra.find("hist");
  const Attribute& label = *c.extra.find("label");
  const Attribute& curvature = *c.extra.find("curvature");
  const std::vector<Case> cases = {
      {"x", 0, -2.5, 4.0, [&](std::size_t i) { return c.points[i].x(); }},
      {"y", 0, 0.0, 10.0, [&](std::size_t i) { return c.points[i].y(); }},
      {"z", 0, -1.0, 1.0, [&](std::size_t i) { return c.points[i].z(); }},
      {"normal_y", 0, -0.2, 0.9, [&](std::size_t i) { return c.normals[i].y(); }},
      {"intensity", 0, -300, 500, [&](std::size_t i) { return c.intensity[i]; }},
      {"r", 0, 50, 120, [&](std::size_t i) { return c.colors[i].r; }},
      {"g", 0, 128, 128, [&](std::size_t i) { return c.colors[i].g; }},
      {"b", 0, 0, 10, [&](std::size_t i) { return c.colors[i].b; }},
      {"curvature", 0, -0.05, 0.02, [&](std::size_t i) { return curvature.get(i); }},
      {"label", 0, 1000, 30000, [&](std::size_t i) { return label.get(i); }},
      {"hist", 2, -1.0, 2.0, [&](std::size_t i) { return hist.get(i, 2); }},
      {"hist", 0, -INFINITY, 0.0, [&](std::size_t i) { return hist.get(i, 0); }},
  };
  for (const Case& k : cases) {
    for (const bool negative : {false, true}) {
      SCOPED_TRACE(k.field + "[" + std::to_string(k.component) + "] negative " +
                   std::to_string(negative));
      const PassThroughOptions o{.field = k.field,
                                 .component = k.component,
                                 .min = k.lo,
                                 .max = k.hi,
                                 .negative = negative};
      const auto want = brute_force(c, k.value, k.lo, k.hi, negative);
      EXPECT_FALSE(want.empty());
      EXPECT_EQ(pass_through_indices(c, o), want);
      EXPECT_TRUE(pass_through(c, o).identical_to(c.select(want)));
    }
  }
}

TEST(PassThrough, NanNeverPassesEvenNegative) {
  PointCloud c;
  c.points = {{0, 0, 0}, {0, 0, std::nanf("")}, {0, 0, 5}};
  c.intensity = {std::nanf(""), 1, 2};
  EXPECT_EQ(pass_through_indices(c, {.field = "z", .min = -1, .max = 1, .negative = true}),
            std::vector<std::size_t>{2});
  EXPECT_EQ(pass_through_indices(c, {.field = "intensity", .min = 10, .max = 20, .negative = true}),
            std::vector<std::size_t>{2});
  // Default limits keep every finite point.
  EXPECT_EQ(pass_through_indices(c, {}), (std::vector<std::size_t>{0, 2}));
}

TEST(PassThrough, KeepOrganizedKeepsTheLayout) {
  PointCloud c = cloud_with_nans(20 * 15, 2);
  c.width = 20;
  c.height = 15;
  const PassThroughOptions o{.field = "x", .min = -5, .max = 5, .keep_organized = true};
  const PointCloud out = pass_through(c, o);
  ASSERT_EQ(out.size(), c.size());
  EXPECT_EQ(out.width, 20u);
  EXPECT_EQ(out.height, 15u);
  const auto kept = pass_through_indices(c, o);
  std::size_t k = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const bool is_kept = k < kept.size() && kept[k] == i;
    if (is_kept) {
      ++k;
      EXPECT_EQ(out.points[i], c.points[i]);
    } else {
      EXPECT_TRUE(std::isnan(out.points[i].x()) && std::isnan(out.points[i].y()) &&
                  std::isnan(out.points[i].z()));
    }
  }
  // Attributes stay as they were, removed points included.
  EXPECT_EQ(out.colors, c.colors);
  EXPECT_EQ(out.extra, c.extra);
  // Unorganized output otherwise.
  PassThroughOptions flat = o;
  flat.keep_organized = false;
  EXPECT_EQ(pass_through(c, flat).height, 1u);
  EXPECT_EQ(pass_through(c, flat).size(), kept.size());
}

TEST(PassThrough, RejectsBadOptionsNamingThem) {
  const PointCloud c = test::random_cloud(10, 3);
  auto option_of = [&](const PassThroughOptions& o) -> std::string {
    try {
      pass_through_indices(c, o);
    } catch (const InvalidArgument& e) {
      return e.option();
    }
    return "(no throw)";
  };
  EXPECT_EQ(option_of({.field = "nope"}), "field");
  EXPECT_EQ(option_of({.field = "hist", .component = 3}), "component");
  EXPECT_EQ(option_of({.field = "z", .component = 1}), "component");
  EXPECT_EQ(option_of({.min = 2, .max = 1}), "min");
  EXPECT_EQ(option_of({.min = std::nan("")}), "min");
  EXPECT_EQ(option_of({.max = std::nan("")}), "max");
  const PointCloud bare = test::random_cloud(10, 3, false);
  try {
    pass_through_indices(bare, {.field = "intensity"});
    ADD_FAILURE() << "no throw for a missing intensity";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.option(), "field");
  }
}
