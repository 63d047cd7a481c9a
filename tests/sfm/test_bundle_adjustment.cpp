#include "cloudforge/sfm/bundle_adjustment.hpp"

#include <gtest/gtest.h>

#include "sfm/geom_synthetic.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

// The true model of a ring scene: every visible point observed with 0.5 px noise.
SfmReconstruction truth_model(const test::RingScene& s, std::uint64_t seed) {
  SfmReconstruction m;
  m.cameras.push_back(s.camera);
  test::SceneRandom rng(seed);
  for (std::size_t i = 0; i < s.poses.size(); ++i) {
    SfmImage image;
    image.name = "image" + std::to_string(i);
    image.registered = true;
    image.pose = s.poses[i];
    m.images.push_back(image);
  }
  for (const Eigen::Vector3d& x : s.points) {
    SfmPoint p;
    p.position = x;
    for (std::uint32_t i = 0; i < m.images.size(); ++i) {
      const Eigen::Vector2d px = camera_project(s.camera, s.poses[i].to_camera(x));
      if (!test::in_image(s.camera, px)) continue;
      SfmImage& image = m.images[i];
      image.points.push_back(px + Eigen::Vector2d(rng.normal(0.5), rng.normal(0.5)));
      image.point3d.push_back(static_cast<std::uint32_t>(m.points.size()));
      p.track.push_back({i, static_cast<std::uint32_t>(image.points.size() - 1)});
    }
    if (p.track.size() >= 2) m.points.push_back(p);
  }
  return m;
}

SfmReconstruction perturbed(SfmReconstruction m, std::uint64_t seed) {
  test::SceneRandom rng(seed);
  for (SfmImage& image : m.images) {
    const Eigen::Vector3d axis(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const Eigen::Vector3d centre =
        image.pose.centre() + Eigen::Vector3d(rng.normal(0.1), rng.normal(0.1), rng.normal(0.1));
    image.pose.rotation =
        (Eigen::Quaterniond(Eigen::AngleAxisd(0.01, axis.normalized())) * image.pose.rotation)
            .normalized();
    image.pose.translation = -(image.pose.rotation * centre);
  }
  for (SfmPoint& p : m.points) {
    p.position += Eigen::Vector3d(rng.normal(0.05), rng.normal(0.05), rng.normal(0.05));
  }
  m.cameras[0].params[0] *= 1.02;
  m.cameras[0].params[3] = 0;
  return m;
}

std::vector<Eigen::Vector3d> centres(const SfmReconstruction& m) {
  std::vector<Eigen::Vector3d> c;
  for (const SfmImage& image : m.images) c.push_back(image.pose.centre());
  return c;
}

TEST(SfmBundleAdjustment, ConvergesToTheTruthFromAPerturbedStart) {
  const auto s = test::ring_scene(8, 300, 31);
  const SfmReconstruction truth = truth_model(s, 1);
  SfmReconstruction m = perturbed(truth, 2);
  const double before = test::aligned_max_error(centres(m), centres(truth));
  const BundleAdjustmentReport r = bundle_adjust(m);
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.initial_rms, 5);
  EXPECT_LT(r.final_rms, 0.75);  // 0.5 px per coordinate: sqrt(2) * 0.5 before fitting
  EXPECT_NEAR(r.final_rms, reprojection_rms(m), 1e-12);
  EXPECT_EQ(r.num_images, 8u);
  EXPECT_EQ(r.num_points, truth.points.size());
  const double after = test::aligned_max_error(centres(m), centres(truth));
  EXPECT_GT(before, 0.05);
  EXPECT_LT(after, 0.01);  // 8 m ring
  EXPECT_NEAR(m.cameras[0].params[0], 1200, 3);
  EXPECT_NEAR(m.cameras[0].params[3], -0.03, 0.006);
  // The gauge: image 0 is held.
  EXPECT_EQ(m.images[0].pose.translation, perturbed(truth, 2).images[0].pose.translation);
}

TEST(SfmBundleAdjustment, BitIdenticalRunToRunAndAgreesWithTwoThreads) {
  const auto s = test::ring_scene(8, 200, 32);
  const SfmReconstruction start = perturbed(truth_model(s, 3), 4);
  SfmReconstruction one = start, two = start, again = start;
  const BundleAdjustmentReport r1 = bundle_adjust(one);
  const BundleAdjustmentReport r1b = bundle_adjust(again);
  BundleAdjustmentOptions o;
  o.num_threads = 2;
  const BundleAdjustmentReport r2 = bundle_adjust(two, o);
  EXPECT_EQ(r1.iterations, r1b.iterations);
  EXPECT_EQ(r1.final_rms, r1b.final_rms);
  EXPECT_NEAR(r1.final_rms, r2.final_rms, 1e-9);
  EXPECT_EQ(one.cameras[0].params, again.cameras[0].params);
  for (std::size_t i = 0; i < one.images.size(); ++i) {
    EXPECT_EQ(one.images[i].pose.rotation.coeffs(), again.images[i].pose.rotation.coeffs());
    EXPECT_EQ(one.images[i].pose.translation, again.images[i].pose.translation);
    EXPECT_LT((one.images[i].pose.translation - two.images[i].pose.translation).norm(), 1e-7);
  }
  for (std::size_t p = 0; p < one.points.size(); ++p) {
    ASSERT_EQ(one.points[p].position, again.points[p].position);
    ASSERT_LT((one.points[p].position - two.points[p].position).norm(), 1e-7);
  }
}

TEST(SfmBundleAdjustment, LocalAdjustmentHoldsTheOtherImages) {
  const auto s = test::ring_scene(8, 200, 33);
  const SfmReconstruction truth = truth_model(s, 5);
  SfmReconstruction m = truth;
  // Only image 3 is off; the others are exact and held.
  m.images[3].pose.translation += Eigen::Vector3d(0.2, -0.1, 0.1);
  BundleAdjustmentOptions o;
  o.images = {3};
  o.refine_focal = o.refine_distortion = false;
  const BundleAdjustmentReport r = bundle_adjust(m, o);
  EXPECT_GT(r.num_images, 1u);  // its neighbours join, held
  EXPECT_LT((m.images[3].pose.centre() - s.poses[3].centre()).norm(), 0.01);
  for (std::size_t i = 0; i < 8; ++i) {
    if (i == 3) continue;
    EXPECT_EQ(m.images[i].pose.translation, truth.images[i].pose.translation);
  }
  EXPECT_EQ(m.cameras[0].params, truth.cameras[0].params);
}

TEST(SfmBundleAdjustment, RejectsBadInput) {
  SfmReconstruction m = truth_model(test::ring_scene(4, 50, 34), 6);
  m.images[1].registered = false;
  BundleAdjustmentOptions o;
  o.images = {1};
  EXPECT_EQ(test::invalid_option_of([&] { bundle_adjust(m, o); }), "images");
  o.images.clear();
  o.loss_scale = 0;
  EXPECT_EQ(test::invalid_option_of([&] { bundle_adjust(m, o); }), "loss_scale");
}

}  // namespace
}  // namespace cloudforge
