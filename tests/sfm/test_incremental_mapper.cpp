#include "cloudforge/sfm/incremental_mapper.hpp"

#include <algorithm>
#include <map>

#include <gtest/gtest.h>

#include "cloudforge/core/parallel.hpp"
#include "sfm/geom_synthetic.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

struct MapperCase {
  SfmMapperInput input;
  std::vector<SfmPose> poses;  // truth, per image
};

// Images of a ring scene (keypoints shuffled, 0.5 px noise), pairs of ring neighbours up to
// `reach` apart with 20% random outlier matches, verified by verify_two_view. `offset` shifts
// image indices (to put several scenes into one input).
void add_ring(MapperCase& c, const test::RingScene& s, std::size_t reach, std::uint64_t seed) {
  test::SceneRandom rng(seed);
  const auto first = static_cast<std::uint32_t>(c.input.images.size());
  const auto camera = static_cast<std::uint32_t>(c.input.cameras.size());
  SfmCamera guess = s.camera;
  guess.params[0] *= 1.03;  // a focal guess 3% off, no distortion guess
  guess.params[3] = 0;
  c.input.cameras.push_back(guess);
  std::vector<std::map<std::size_t, std::uint32_t>> keypoint_of(s.poses.size());
  for (std::size_t i = 0; i < s.poses.size(); ++i) {
    SfmImage image;
    image.name = "ring" + std::to_string(seed) + "_" + std::to_string(i);
    image.camera = camera;
    std::vector<std::size_t> visible;
    for (std::size_t p = 0; p < s.points.size(); ++p) {
      if (test::in_image(s.camera, camera_project(s.camera, s.poses[i].to_camera(s.points[p])))) {
        visible.push_back(p);
      }
    }
    for (std::size_t k = visible.size(); k > 1; --k)
      std::swap(visible[k - 1], visible[rng.below(k)]);
    for (std::size_t p : visible) {
      keypoint_of[i][p] = static_cast<std::uint32_t>(image.points.size());
      image.points.push_back(camera_project(s.camera, s.poses[i].to_camera(s.points[p])) +
                             Eigen::Vector2d(rng.normal(0.5), rng.normal(0.5)));
    }
    c.input.images.push_back(image);
    c.poses.push_back(s.poses[i]);
  }
  const std::size_t n = s.poses.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t step = 1; step <= reach; ++step) {
      const std::size_t j = (i + step) % n;
      std::vector<KeypointMatch> matches;
      for (const auto& [p, ka] : keypoint_of[i]) {
        const auto it = keypoint_of[j].find(p);
        if (it != keypoint_of[j].end()) matches.push_back({ka, it->second});
      }
      const std::size_t outliers = matches.size() / 4;
      const auto na = static_cast<std::uint32_t>(keypoint_of[i].size());
      const auto nb = static_cast<std::uint32_t>(keypoint_of[j].size());
      for (std::size_t o = 0; o < outliers; ++o) {
        matches.push_back(
            {static_cast<std::uint32_t>(rng.below(na)), static_cast<std::uint32_t>(rng.below(nb))});
      }
      SfmVerifiedPair pair;
      pair.image_a = first + static_cast<std::uint32_t>(i);
      pair.image_b = first + static_cast<std::uint32_t>(j);
      const SfmImage& a = c.input.images[pair.image_a];
      const SfmImage& b = c.input.images[pair.image_b];
      pair.geometry = verify_two_view(guess, a.points, guess, b.points, matches, {.seed = i});
      pair.matches = pair.geometry.inliers;
      c.input.pairs.push_back(pair);
    }
  }
}

double centre_error(const SfmReconstruction& m, const MapperCase& c, std::size_t first,
                    std::size_t count) {
  std::vector<Eigen::Vector3d> est, truth;
  for (std::size_t i = first; i < first + count; ++i) {
    est.push_back(m.images[i].pose.centre());
    truth.push_back(c.poses[i].centre());
  }
  return test::aligned_max_error(est, truth);
}

TEST(SfmIncrementalMapper, TracksFromMatches) {
  SfmMapperInput in;
  in.cameras.push_back(make_camera(CameraModel::SimplePinhole, 100, 100, 100));
  for (int i = 0; i < 3; ++i) {
    SfmImage image;
    image.points.assign(4, Eigen::Vector2d(1, 1));
    in.images.push_back(image);
  }
  // 0:0-1:1-2:2 and 0:1-1:2-2:0 are tracks; 1:3 matches both 0:2 and 0:3: the second (weaker
  // pair order, later) union is refused, leaving 0:2-1:3.
  in.pairs.push_back({0, 1, {{0, 1}, {1, 2}, {2, 3}, {3, 3}}, {}});
  in.pairs.push_back({1, 2, {{1, 2}, {2, 0}}, {}});
  const auto tracks = build_tracks(in);
  ASSERT_EQ(tracks.size(), 3u);
  EXPECT_EQ(tracks[0].size(), 3u);
  EXPECT_EQ(tracks[0][0].image, 0u);
  EXPECT_EQ(tracks[0][2].keypoint, 2u);
  EXPECT_EQ(tracks[1][2].keypoint, 0u);
  ASSERT_EQ(tracks[2].size(), 2u);
  EXPECT_EQ(tracks[2][0].keypoint, 2u);
  EXPECT_EQ(tracks[2][1].image, 1u);
  EXPECT_EQ(tracks[2][1].keypoint, 3u);
  in.pairs.push_back({0, 5, {}, {}});
  EXPECT_EQ(test::invalid_option_of([&] { build_tracks(in); }), "pairs");
}

TEST(SfmIncrementalMapper, RecoversASyntheticRing) {
  MapperCase c;
  add_ring(c, test::ring_scene(10, 500, 41), 2, 1);
  const SfmMapperResult r = reconstruct_incremental(c.input);
  ASSERT_EQ(r.models.size(), 1u);
  EXPECT_TRUE(r.unregistered.empty());
  const SfmReconstruction& m = r.models[0];
  EXPECT_EQ(r.stats[0].registered_images, 10u);
  EXPECT_GT(r.stats[0].points, 400u);
  EXPECT_LT(r.stats[0].mean_reprojection_error, 0.8);
  EXPECT_GT(r.stats[0].mean_track_length, 3);
  EXPECT_LT(centre_error(m, c, 0, 10), 0.01);    // ring radius 8
  EXPECT_NEAR(m.cameras[0].params[0], 1200, 5);  // the 3% focal error is refined away
}

TEST(SfmIncrementalMapper, DeterministicAndDisconnectedComponents) {
  MapperCase c;
  add_ring(c, test::ring_scene(8, 300, 42), 2, 2);
  add_ring(c, test::ring_scene(6, 300, 43, 6), 1, 3);
  SfmImage lonely;
  lonely.name = "lonely";
  lonely.points.assign(5, Eigen::Vector2d(10, 10));
  c.input.images.push_back(lonely);
  set_thread_limit(1);
  const SfmMapperResult r = reconstruct_incremental(c.input);
  ASSERT_EQ(r.models.size(), 2u);
  EXPECT_EQ(r.stats[0].registered_images, 8u);
  EXPECT_EQ(r.stats[1].registered_images, 6u);
  EXPECT_LT(centre_error(r.models[0], c, 0, 8), 0.01);
  EXPECT_LT(centre_error(r.models[1], c, 8, 6), 0.01);
  ASSERT_EQ(r.unregistered.size(), 1u);
  EXPECT_EQ(r.unregistered[0].image, 14u);
  EXPECT_FALSE(r.unregistered[0].reason.empty());
  set_thread_limit(2);
  const SfmMapperResult again = reconstruct_incremental(c.input);
  set_thread_limit(0);
  ASSERT_EQ(again.models.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    ASSERT_EQ(again.models[k].points.size(), r.models[k].points.size());
    for (std::size_t i = 0; i < r.models[k].images.size(); ++i) {
      EXPECT_EQ(again.models[k].images[i].pose.translation, r.models[k].images[i].pose.translation);
    }
  }
}

}  // namespace
}  // namespace cloudforge

namespace cloudforge {
namespace {

TEST(SfmIncrementalMapper, SurvivesOutlierTracksPastVerification) {
  MapperCase c;
  add_ring(c, test::ring_scene(10, 500, 44), 2, 4);
  // 8% wrong matches slipped past verification: they merge tracks (dropped when one image
  // appears twice) or add wrong observations the triangulation and filtering must reject.
  test::SceneRandom rng(9);
  for (SfmVerifiedPair& pair : c.input.pairs) {
    const std::size_t extra = pair.matches.size() * 8 / 100;
    const auto na = static_cast<std::uint32_t>(c.input.images[pair.image_a].points.size());
    const auto nb = static_cast<std::uint32_t>(c.input.images[pair.image_b].points.size());
    for (std::size_t k = 0; k < extra; ++k) {
      pair.matches.push_back(
          {static_cast<std::uint32_t>(rng.below(na)), static_cast<std::uint32_t>(rng.below(nb))});
    }
  }
  std::size_t calls = 0, last = 0;
  SfmMapperOptions o;
  o.progress = [&](const SfmMapperProgress& p) {
    ++calls;
    EXPECT_GE(p.registered, last);
    last = p.registered;
    EXPECT_EQ(p.total, 10u);
  };
  const SfmMapperResult r = reconstruct_incremental(c.input, o);
  ASSERT_EQ(r.models.size(), 1u);
  EXPECT_EQ(r.stats[0].registered_images, 10u);
  EXPECT_LT(r.stats[0].mean_reprojection_error, 0.8);
  EXPECT_LT(centre_error(r.models[0], c, 0, 10), 0.02);
  EXPECT_EQ(calls, 8u);  // one per image after the initial pair
  EXPECT_EQ(last, 10u);
  // No observation of a kept point reprojects badly.
  for (const SfmPoint& p : r.models[0].points) {
    for (const SfmObservation& ob : p.track) {
      const SfmImage& im = r.models[0].images[ob.image];
      const Eigen::Vector2d px =
          camera_project(r.models[0].cameras[im.camera], im.pose.to_camera(p.position));
      ASSERT_LT((px - im.points[ob.keypoint]).norm(), scaled_max_error(4, 1600, 1200));
    }
  }
}

}  // namespace
}  // namespace cloudforge

namespace cloudforge {
namespace {

TEST(SfmIncrementalMapper, NoInitialPairIsReportedNotThrown) {
  MapperCase c;
  add_ring(c, test::ring_scene(6, 200, 45), 1, 5);
  SfmMapperOptions o;
  o.init_min_inliers = 100000;  // no pair qualifies
  const SfmMapperResult r = reconstruct_incremental(c.input, o);
  EXPECT_TRUE(r.models.empty());
  ASSERT_EQ(r.unregistered.size(), 6u);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings[0].find("no initial pair"), std::string::npos);
  // Cancellation.
  std::atomic<bool> cancel{true};
  SfmMapperOptions co;
  co.cancel = &cancel;
  EXPECT_THROW(reconstruct_incremental(c.input, co), Cancelled);
  // A bad camera index is an InvalidArgument.
  c.input.images[0].camera = 7;
  EXPECT_EQ(test::invalid_option_of([&] { reconstruct_incremental(c.input); }), "images");
}

}  // namespace
}  // namespace cloudforge
