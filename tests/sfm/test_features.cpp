// SIFT against analytic ground truth: blobs at known sub-pixel centres, and a textured scene seen
// through a known similarity transform, rendered exactly (no resampling) in both images.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/sfm/features.hpp"
#include "cloudforge/sfm/matching.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

namespace {

struct Blob {
  double x, y, sigma, amplitude;
};

// An 8-bit image of Gaussian blobs on grey; pixel (i, j) samples the scene at (i + 0.5, j + 0.5)
// after mapping through `to_scene` (COLMAP's pixel convention).
template <typename Map>
Image render(const std::vector<Blob>& blobs, std::uint32_t w, std::uint32_t h, Map to_scene) {
  Image im = Image::make(w, h, 1, PixelType::UInt8);
  for (std::uint32_t j = 0; j < h; ++j) {
    for (std::uint32_t i = 0; i < w; ++i) {
      const Eigen::Vector2d s = to_scene(Eigen::Vector2d(i + 0.5, j + 0.5));
      double v = 128;
      for (const Blob& b : blobs) {
        const double dx = s.x() - b.x, dy = s.y() - b.y;
        const double r2 = dx * dx + dy * dy;
        if (r2 < 25 * b.sigma * b.sigma) v += b.amplitude * std::exp(-r2 / (2 * b.sigma * b.sigma));
      }
      im.at<std::uint8_t>(i, j) = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  }
  return im;
}

std::vector<Blob> random_blobs(std::size_t n, double extent, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(0, extent), sig(1.5, 6), amp(-100, 100);
  std::vector<Blob> blobs;
  for (std::size_t k = 0; k < n; ++k) blobs.push_back({pos(rng), pos(rng), sig(rng), amp(rng)});
  return blobs;
}

const auto kIdentity = [](const Eigen::Vector2d& p) { return p; };

}  // namespace

TEST(SfmFeatures, KeypointsSitOnBlobCentresInColmapsConvention) {
  // Isolated blobs on a grid, sub-pixel offsets varied.
  std::vector<Blob> blobs;
  for (int r = 0; r < 5; ++r) {
    for (int c = 0; c < 5; ++c) {
      blobs.push_back({40.0 + 50 * c + 0.13 * r + 0.31 * c, 40.0 + 50 * r + 0.37 * c, 3.0, 100});
    }
  }
  const Image im = render(blobs, 280, 280, kIdentity);
  const SiftFeatures f = extract_sift(im);
  double sum_dx = 0, sum_dy = 0;
  int found = 0;
  for (const Blob& b : blobs) {
    double best = 1e9;
    const SiftKeypoint* k = nullptr;
    for (const SiftKeypoint& kp : f.keypoints) {
      const double d = std::hypot(kp.x - b.x, kp.y - b.y);
      if (d < best) {
        best = d;
        k = &kp;
      }
    }
    ASSERT_NE(k, nullptr);
    EXPECT_LT(best, 0.3) << "blob at " << b.x << ", " << b.y;
    sum_dx += k->x - b.x;
    sum_dy += k->y - b.y;
    ++found;
    EXPECT_NEAR(k->scale, b.sigma, 0.2 * b.sigma);  // a blob of sigma s peaks at scale s
  }
  // No systematic offset (OpenCV's integer centres and 2x upsampling are accounted for).
  EXPECT_LT(std::abs(sum_dx / found), 0.08);
  EXPECT_LT(std::abs(sum_dy / found), 0.08);
}

TEST(SfmFeatures, MatchesMapThroughAKnownSimilarity) {
  const std::vector<Blob> blobs = random_blobs(900, 400, 11);
  const Image a = render(blobs, 400, 400, kIdentity);
  // Image b: the scene rotated by 30 degrees and scaled by 0.8 about the scene centre:
  // p_b = s R (p_a - c) + c'.
  const double theta = 30 * std::numbers::pi / 180, s = 0.8;
  const Eigen::Rotation2Dd rot(theta);
  const Eigen::Vector2d c(200, 200), cb(180, 180);
  const auto b_to_scene = [&](const Eigen::Vector2d& p) -> Eigen::Vector2d {
    return rot.inverse() * ((p - cb) / s) + c;
  };
  const Image b = render(blobs, 360, 360, b_to_scene);
  const SiftFeatures fa = extract_sift(a), fb = extract_sift(b);
  ASSERT_GT(fa.size(), 300u);
  const std::vector<KeypointMatch> m = match_descriptors(fa, fb);
  ASSERT_GT(m.size(), 150u);
  std::vector<double> err, dangle;
  for (const KeypointMatch& x : m) {
    const SiftKeypoint &ka = fa.keypoints[x.a], &kb = fb.keypoints[x.b];
    const Eigen::Vector2d pb = s * (rot * (Eigen::Vector2d(ka.x, ka.y) - c)) + cb;
    err.push_back((pb - Eigen::Vector2d(kb.x, kb.y)).norm());
    dangle.push_back(
        std::remainder(static_cast<double>(kb.orientation - ka.orientation), 2 * std::numbers::pi));
  }
  std::vector<double> sorted = err;
  std::sort(sorted.begin(), sorted.end());
  const auto within =
      static_cast<double>(std::count_if(err.begin(), err.end(), [](double e) { return e < 1.0; }));
  EXPECT_GT(within / static_cast<double>(err.size()), 0.95);
  EXPECT_LT(sorted[sorted.size() / 2], 0.25);
  // Orientation turns with the image: Rotation2D(theta) turns +x towards +y, and so do angles.
  std::vector<double> inlier_angles;
  for (std::size_t k = 0; k < err.size(); ++k) {
    if (err[k] < 1.0) inlier_angles.push_back(dangle[k]);
  }
  std::sort(inlier_angles.begin(), inlier_angles.end());
  EXPECT_NEAR(inlier_angles[inlier_angles.size() / 2], theta, 0.05);
}

TEST(SfmFeatures, DeterministicAndTopKIsAPrefix) {
  const Image im = render(random_blobs(600, 300, 5), 300, 300, kIdentity);
  set_sift_threads(1);
  const SiftFeatures one = extract_sift(im);
  set_sift_threads(0);
  const SiftFeatures many = extract_sift(im);
  ASSERT_EQ(one.size(), many.size());
  EXPECT_EQ(one.descriptors, many.descriptors);
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one.keypoints[i].x, many.keypoints[i].x);
    EXPECT_EQ(one.keypoints[i].response, many.keypoints[i].response);
  }
  for (std::size_t i = 1; i < one.size(); ++i) {
    EXPECT_GE(one.keypoints[i - 1].response, one.keypoints[i].response);
  }
  const SiftFeatures top = extract_sift(im, {.max_num_features = 50});
  ASSERT_EQ(top.size(), 50u);
  for (std::size_t i = 0; i < 50; ++i) EXPECT_EQ(top.keypoints[i].x, one.keypoints[i].x);
  EXPECT_TRUE(std::equal(top.descriptors.begin(), top.descriptors.end(), one.descriptors.begin()));
}

TEST(SfmFeatures, ConcurrentCallsGiveTheSequentialResults) {
  std::vector<Image> images;
  for (std::uint32_t k = 0; k < 4; ++k)
    images.push_back(render(random_blobs(300, 160, 20 + k), 160, 160, kIdentity));
  std::vector<SiftFeatures> sequential, parallel(images.size());
  for (const Image& im : images) sequential.push_back(extract_sift(im));
  parallel_for(images.size(), 1, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) parallel[i] = extract_sift(images[i]);
  });
  for (std::size_t i = 0; i < images.size(); ++i) {
    EXPECT_EQ(parallel[i].descriptors, sequential[i].descriptors);
    ASSERT_EQ(parallel[i].size(), sequential[i].size());
    EXPECT_GT(parallel[i].size(), 20u);
  }
}

TEST(SfmFeatures, RootSiftDescriptorsAreUnitLengthTimes512) {
  const Image im = render(random_blobs(300, 200, 6), 200, 200, kIdentity);
  const SiftFeatures f = extract_sift(im);
  ASSERT_GT(f.size(), 50u);
  for (std::size_t i = 0; i < f.size(); ++i) {
    double n2 = 0;
    for (std::size_t k = 0; k < kSiftDescriptorSize; ++k)
      n2 += f.descriptor(i)[k] * f.descriptor(i)[k];
    // sqrt of an L1-normalised vector has L2 norm 1; rounding and the 255 clamp shave a little.
    EXPECT_NEAR(std::sqrt(n2) / 512, 1.0, 0.03);
  }
  const SiftFeatures l2 = extract_sift(im, {.root_sift = false});
  ASSERT_EQ(l2.size(), f.size());
  EXPECT_NE(l2.descriptors, f.descriptors);
}

TEST(SfmFeatures, BadInputIsRefused) {
  EXPECT_EQ(test::invalid_option_of([] { extract_sift(Image{}); }), "image");
  const Image f32 = Image::make(16, 16, 1, PixelType::Float32);
  EXPECT_EQ(test::invalid_option_of([&] { extract_sift(f32); }), "image");
  const Image g = Image::make(16, 16, 1, PixelType::UInt8);
  EXPECT_EQ(test::invalid_option_of([&] { extract_sift(g, {.max_num_features = 0}); }),
            "max_num_features");
  EXPECT_EQ(test::invalid_option_of([&] { extract_sift(g, {.edge_threshold = 1}); }),
            "edge_threshold");
  EXPECT_TRUE(extract_sift(g).keypoints.empty());  // flat: nothing, no error
}
