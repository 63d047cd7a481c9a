#include "cloudforge/features/pfh.hpp"

#include <cmath>
#include <numeric>

#include <gtest/gtest.h>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "features/pcl_feature_fixture.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

TEST(Pfh, MatchesPclOnBunny) {
  CLOUDFORGE_REQUIRE_DATA(path, "clouds/bun0.pcd");
  const test::PclFeatureFixture fx = test::read_pcl_feature_fixture();
  ASSERT_EQ(fx.pfh.size(), 4u);
  const PointCloud c = read_pcd(path);
  const FeatureHistograms h =
      estimate_pfh(c, {.neighborhood = Neighborhood::within(static_cast<float>(fx.pfh_radius))});
  ASSERT_EQ(h.bins, kPfhBins);
  for (const auto& row : fx.pfh) {
    ASSERT_EQ(row.values.size(), kPfhBins);
    const auto ours = h.of(row.index);
    for (std::size_t b = 0; b < kPfhBins; ++b) {
      EXPECT_NEAR(ours[b], row.values[b], 2e-3f) << "point " << row.index << " bin " << b;
    }
  }
}

TEST(Pfh, SumsTo100StoredAndDeterministic) {
  CLOUDFORGE_REQUIRE_DATA(path, "clouds/bun0.pcd");
  PointCloud c = read_pcd(path);
  set_thread_limit(1);
  const FeatureHistograms a = estimate_pfh(c, {.neighborhood = Neighborhood::within(0.03f)});
  set_thread_limit(0);
  const std::size_t invalid = add_pfh(c, {.neighborhood = Neighborhood::within(0.03f)}).invalid;
  EXPECT_EQ(invalid, 0u);
  const Attribute* p = c.extra.find("pfh");
  ASSERT_NE(p, nullptr);
  ASSERT_EQ(p->count, kPfhBins);
  const auto stored = p->as<float>();
  EXPECT_TRUE(std::equal(stored.begin(), stored.end(), a.values.begin(), a.values.end()));
  for (std::size_t i = 0; i < c.size(); ++i) {
    const auto h = a.of(i);
    ASSERT_NEAR(std::accumulate(h.begin(), h.end(), 0.0), 100.0, 1e-3) << i;
  }
}

}  // namespace
}  // namespace cloudforge
