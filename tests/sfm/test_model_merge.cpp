// Sub-model merging and image grouping on synthetic models with exact answers: two halves of a
// ring of cameras, one moved by a known similarity, merge back into the truth; the view graph of
// a long ring is cut into overlapping groups of bounded size.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/split_mix.hpp"
#include "cloudforge/sfm/camera_evaluation.hpp"
#include "cloudforge/sfm/image_groups.hpp"
#include "cloudforge/sfm/model_merge.hpp"
#include "sfm/track_completion.hpp"

namespace cloudforge {
namespace {

// `views` cameras on a ring of radius 5 looking at the origin; every point seen by every view,
// keypoint k of each image observing point k.
SfmReconstruction ring_scene(std::size_t views, std::size_t points) {
  SfmReconstruction m;
  m.cameras.push_back({CameraModel::SimplePinhole, 800, 600, {600, 400, 300}});
  SplitMix64 rng(7);
  auto uniform = [&rng] { return static_cast<double>(rng.next() >> 11) * 0x1.0p-53 * 2 - 1; };
  for (std::size_t p = 0; p < points; ++p) {
    SfmPoint point;
    point.position = Eigen::Vector3d(uniform(), uniform(), uniform());
    m.points.push_back(point);
  }
  for (std::size_t v = 0; v < views; ++v) {
    const double a = 2 * M_PI * static_cast<double>(v) / static_cast<double>(views);
    const Eigen::Vector3d centre(5 * std::cos(a), 5 * std::sin(a), 0.5);
    const Eigen::Vector3d z = -centre.normalized();
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
    Eigen::Matrix3d r;
    r << x.transpose(), z.cross(x).transpose(), z.transpose();
    SfmImage image;
    image.name = "v" + std::to_string(v);
    image.registered = true;
    image.pose.rotation = Eigen::Quaterniond(r);
    image.pose.translation = -(r * centre);
    for (std::size_t p = 0; p < points; ++p) {
      const Eigen::Vector3d c = image.pose.to_camera(m.points[p].position);
      image.points.emplace_back(600 * c.x() / c.z() + 400, 600 * c.y() / c.z() + 300);
      image.point3d.push_back(static_cast<std::uint32_t>(p));
      m.points[p].track.push_back({static_cast<std::uint32_t>(v), static_cast<std::uint32_t>(p)});
    }
    m.images.push_back(std::move(image));
  }
  return m;
}

// The part of `full` that images [first, last] see, its points listed in reverse order.
SfmReconstruction sub_model(const SfmReconstruction& full, std::uint32_t first,
                            std::uint32_t last) {
  SfmReconstruction m = full;
  m.points.clear();
  for (std::uint32_t i = 0; i < m.images.size(); ++i) {
    m.images[i].registered = i >= first && i <= last;
    std::fill(m.images[i].point3d.begin(), m.images[i].point3d.end(), kInvalidId);
  }
  for (std::size_t p = full.points.size(); p-- > 0;) {
    SfmPoint point = full.points[p];
    std::erase_if(point.track,
                  [&](const SfmObservation& o) { return o.image < first || o.image > last; });
    const auto index = static_cast<std::uint32_t>(m.points.size());
    for (const auto& o : point.track) m.images[o.image].point3d[o.keypoint] = index;
    m.points.push_back(std::move(point));
  }
  return m;
}

void move_by(SfmReconstruction& m, const SimilarityTransform& t) {
  for (auto& p : m.points) p.position = t.apply(p.position);
  for (auto& image : m.images) {
    const Eigen::Matrix3d r = image.pose.rotation.toRotationMatrix() * t.rotation.transpose();
    const Eigen::Vector3d c = t.apply(image.pose.centre());
    image.pose.rotation = Eigen::Quaterniond(r);
    image.pose.translation = -(r * c);
  }
}

TEST(SfmModelMerge, JoinsTwoOverlappingHalvesIntoTheTruth) {
  const SfmReconstruction truth = ring_scene(10, 300);
  const SfmReconstruction a = sub_model(truth, 0, 5);
  SfmReconstruction b = sub_model(truth, 4, 9);
  SimilarityTransform t;
  t.scale = 2.5;
  t.rotation = Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -1, 0.5).normalized()).matrix();
  t.translation = Eigen::Vector3d(3, -7, 11);
  move_by(b, t);
  const ModelMergeResult r = merge_models({a, b});
  ASSERT_TRUE(r.merged[1]) << (r.notes.empty() ? "" : r.notes[0]);
  EXPECT_EQ(r.inliers[1], 300u);
  EXPECT_NEAR(r.transforms[1].scale, 1 / 2.5, 1e-4);
  // Every camera back where it was (a is the reference, so no alignment is needed).
  for (std::size_t i = 0; i < truth.images.size(); ++i) {
    ASSERT_TRUE(r.model.images[i].registered) << i;
    EXPECT_LT((r.model.images[i].pose.centre() - truth.images[i].pose.centre()).norm(), 1e-3) << i;
  }
  // The tracks met: one point per true point, seen by all ten images.
  ASSERT_EQ(r.model.points.size(), 300u);
  for (const SfmPoint& p : r.model.points) EXPECT_EQ(p.track.size(), 10u);
  EXPECT_LT(compare_cameras(r.model, cameras_of(truth)).max_centre_error, 1e-3);
}

TEST(SfmModelMerge, LeavesOutAModelThatSharesNothing) {
  const SfmReconstruction truth = ring_scene(10, 100);
  const ModelMergeResult r = merge_models({sub_model(truth, 0, 3), sub_model(truth, 6, 9)});
  EXPECT_FALSE(r.merged[1]);
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_NE(r.notes[0].find("shares 0 points"), std::string::npos) << r.notes[0];
  EXPECT_FALSE(r.model.images[7].registered);
}

TEST(SfmTrackCompletion, JoinsTracksThatMatchesLinkAcrossGroups) {
  // Two groups saw the same points apart: images 0-4 and 5-9 share no image, so each true point
  // is two points of 5 observations. The matches between images 4 and 5 link them.
  const SfmReconstruction truth = ring_scene(10, 200);
  SfmReconstruction m = sub_model(truth, 0, 4);
  const SfmReconstruction b = sub_model(truth, 5, 9);
  for (std::uint32_t i = 5; i < 10; ++i) m.images[i] = b.images[i];
  for (const SfmPoint& p : b.points) {
    const auto index = static_cast<std::uint32_t>(m.points.size());
    for (const auto& o : p.track) m.images[o.image].point3d[o.keypoint] = index;
    m.points.push_back(p);
  }
  ASSERT_EQ(m.points.size(), 400u);
  SfmVerifiedPair link;
  link.image_a = 4;
  link.image_b = 5;
  for (std::uint32_t k = 0; k < 200; ++k) link.matches.push_back({k, k});
  // One wrong match (keypoint 0 to keypoint 1: another point) must not join two points.
  link.matches[0] = {0, 1};
  const auto counts = sfm_detail::complete_tracks(m, std::span(&link, 1), 4);
  EXPECT_EQ(counts.points_merged, 199u);
  EXPECT_EQ(m.points.size(), 201u);
  std::size_t full = 0;
  for (const SfmPoint& p : m.points) full += p.track.size() == 10;
  EXPECT_EQ(full, 199u);
  for (std::uint32_t i = 0; i < 10; ++i) {
    for (std::uint32_t k = 0; k < 200; ++k) {
      const std::uint32_t p = m.images[i].point3d[k];
      ASSERT_NE(p, kInvalidId);
      const auto& track = m.points[p].track;
      EXPECT_EQ(
          std::count_if(track.begin(), track.end(),
                        [&](const SfmObservation& o) { return o.image == i && o.keypoint == k; }),
          1);
    }
  }
}

TEST(SfmImageGroups, CutsALongRingIntoOverlappingBoundedGroups) {
  const std::size_t n = 19;
  std::vector<SfmVerifiedPair> pairs;
  for (std::uint32_t i = 0; i < n; ++i) {
    for (std::uint32_t d : {1u, 2u}) {
      SfmVerifiedPair p;
      p.image_a = std::min(i, static_cast<std::uint32_t>((i + d) % n));
      p.image_b = std::max(i, static_cast<std::uint32_t>((i + d) % n));
      p.matches.assign(d == 1 ? 300 : 100, KeypointMatch{});
      pairs.push_back(p);
    }
  }
  const ImageGroupingOptions options{.max_group_images = 7, .overlap = 0.25, .min_overlap = 3};
  const auto groups = group_images(n, pairs, options);
  ASSERT_GE(groups.size(), 3u);
  std::set<std::uint32_t> covered;
  for (const auto& g : groups) {
    EXPECT_LE(g.size(), 7u + 3u);
    covered.insert(g.begin(), g.end());
    // Each group shares at least 3 images with some other group.
    std::size_t best = 0;
    for (const auto& h : groups) {
      if (&h == &g) continue;
      std::vector<std::uint32_t> common;
      std::set_intersection(g.begin(), g.end(), h.begin(), h.end(), std::back_inserter(common));
      best = std::max(best, common.size());
    }
    EXPECT_GE(best, 3u);
  }
  EXPECT_EQ(covered.size(), n);
  EXPECT_EQ(group_images(n, pairs, options), groups);  // deterministic
  // A small graph is one group; isolated images are groups of one.
  const auto small = group_images(n + 2, pairs, {.max_group_images = 50});
  ASSERT_EQ(small.size(), 3u);
  EXPECT_EQ(small[0].size(), n);
  EXPECT_THROW(group_images(n, pairs, {.max_group_images = 2}), InvalidArgument);
  // Four images cut in two, each half grown by the other: one group, not the same one twice.
  const std::vector<SfmVerifiedPair> four(pairs.begin(), pairs.begin() + 5);
  const auto few = group_images(4, four, {.max_group_images = 3});
  for (std::size_t g = 1; g < few.size(); ++g) EXPECT_NE(few[g], few[g - 1]);
}

}  // namespace
}  // namespace cloudforge
