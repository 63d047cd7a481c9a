// SIFT through OpenCV 4.6, selected and ordered deterministically, RootSIFT quantised as COLMAP.
#include "cloudforge/sfm/features.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <tuple>

#include "cloudforge/core/error.hpp"
#include "sfm/feat_opencv.hpp"

namespace cloudforge {
namespace {

void check_options(const SiftOptions& o) {
  if (o.max_num_features == 0) throw InvalidArgument("max_num_features", "must be at least 1");
  if (o.octave_resolution < 1 || o.octave_resolution > 8) {
    throw InvalidArgument("octave_resolution", "must be in 1..8");
  }
  if (!(o.peak_threshold >= 0) || !std::isfinite(o.peak_threshold)) {
    throw InvalidArgument("peak_threshold", "must be a number >= 0");
  }
  if (!(o.edge_threshold > 1) || !std::isfinite(o.edge_threshold)) {
    throw InvalidArgument("edge_threshold", "must be a number > 1");
  }
  if (!(o.sigma > 0) || !std::isfinite(o.sigma)) {
    throw InvalidArgument("sigma", "must be a positive number");
  }
}

// The 8-bit grey image as an OpenCV matrix (a view when it already is one).
cv::Mat grey_view(const Image& image, cv::Mat& storage) {
  if (image.empty() || image.width == 0 || image.height == 0) {
    throw InvalidArgument("image", "is empty");
  }
  if (image.type != PixelType::UInt8) {
    throw InvalidArgument("image", "SIFT needs an 8-bit image (load it with load_sfm_image)");
  }
  if (image.data.size() != static_cast<std::size_t>(image.height) * image.row_bytes()) {
    throw InvalidArgument("image", "its data does not match its size");
  }
  const int rows = static_cast<int>(image.height), cols = static_cast<int>(image.width);
  const int ch = static_cast<int>(image.channels);
  cv::Mat view(rows, cols, CV_8UC(ch), const_cast<std::byte*>(image.data.data()));
  if (ch == 1) return view;
  if (ch == 2) {
    cv::extractChannel(view, storage, 0);
  } else {
    cv::cvtColor(view, storage, ch == 3 ? cv::COLOR_RGB2GRAY : cv::COLOR_RGBA2GRAY);
  }
  return storage;
}

// Strongest first; the rest of the key only breaks ties, so the order is total.
bool stronger(const cv::KeyPoint& p, const cv::KeyPoint& q) {
  return std::make_tuple(-p.response, p.pt.x, p.pt.y, p.size, p.angle, p.octave) <
         std::make_tuple(-q.response, q.pt.x, q.pt.y, q.size, q.angle, q.octave);
}

// One descriptor: OpenCV's (L2-normalised, clamped at 0.2, x512, rounded) as COLMAP stores it.
void quantise(const float* in, bool root, std::uint8_t* out) {
  if (!root) {
    for (std::size_t k = 0; k < kSiftDescriptorSize; ++k) {
      out[k] = static_cast<std::uint8_t>(std::clamp(std::lround(in[k]), 0L, 255L));
    }
    return;
  }
  double l1 = 0;
  for (std::size_t k = 0; k < kSiftDescriptorSize; ++k) l1 += std::abs(in[k]);
  for (std::size_t k = 0; k < kSiftDescriptorSize; ++k) {
    const double v = l1 > 0 ? std::sqrt(std::abs(in[k]) / l1) : 0.0;
    out[k] = static_cast<std::uint8_t>(std::min(255L, std::lround(512.0 * v)));
  }
}

}  // namespace

SiftFeatures extract_sift(const Image& image, const SiftOptions& options) {
  check_options(options);
  cv::Mat storage;
  const cv::Mat grey = grey_view(image, storage);
  // OpenCV rejects |D| < contrastThreshold / nOctaveLayers; COLMAP (VLFeat) |D| < peak_threshold.
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create(0, options.octave_resolution,
                                            options.peak_threshold * options.octave_resolution,
                                            options.edge_threshold, options.sigma);
  std::vector<cv::KeyPoint> keypoints;
  sift->detect(grey, keypoints);
  std::sort(keypoints.begin(), keypoints.end(), stronger);
  // Exact duplicates (OpenCV may report one extremum twice) would only repeat a descriptor.
  keypoints.erase(std::unique(keypoints.begin(), keypoints.end(),
                              [](const cv::KeyPoint& p, const cv::KeyPoint& q) {
                                return p.pt == q.pt && p.size == q.size && p.angle == q.angle &&
                                       p.response == q.response && p.octave == q.octave;
                              }),
                  keypoints.end());
  if (keypoints.size() > options.max_num_features) keypoints.resize(options.max_num_features);
  SiftFeatures out;
  if (keypoints.empty()) return out;
  cv::Mat descriptors;
  const std::size_t wanted = keypoints.size();
  sift->compute(grey, keypoints, descriptors);
  if (keypoints.size() != wanted || descriptors.rows != static_cast<int>(wanted) ||
      descriptors.cols != static_cast<int>(kSiftDescriptorSize) || descriptors.type() != CV_32F) {
    throw Error("extract_sift: OpenCV's SIFT changed the keypoints while describing them");
  }
  out.keypoints.resize(wanted);
  out.descriptors.resize(wanted * kSiftDescriptorSize);
  for (std::size_t i = 0; i < wanted; ++i) {
    const cv::KeyPoint& k = keypoints[i];
    SiftKeypoint& o = out.keypoints[i];
    // OpenCV's pixel centres are at integers (COLMAP's at +0.5); its 2x upsampling (linear,
    // half-pixel centres) then maps back with a plain x0.5, which puts keypoints 0.25 pixel
    // late: -0.25. Measured on Gaussian blobs at known centres (tests/sfm/test_features.cpp).
    o.x = k.pt.x + 0.25f;
    o.y = k.pt.y + 0.25f;
    o.scale = k.size / 2;
    o.orientation = k.angle * static_cast<float>(std::numbers::pi / 180.0);
    o.response = k.response;
    quantise(descriptors.ptr<float>(static_cast<int>(i)), options.root_sift,
             out.descriptors.data() + i * kSiftDescriptorSize);
  }
  return out;
}

std::size_t sift_peak_bytes(std::uint32_t width, std::uint32_t height) {
  // Octave -1 is 4 w h floats per level, (levels + 3) Gaussians and (levels + 2) DoGs, the other
  // octaves a third more; plus the float copies of the input and its upsampled base.
  const double pixels = static_cast<double>(width) * height;
  return static_cast<std::size_t>(pixels * (4.0 * 4 * 11 * 4 / 3 + 4.0 * 4 * 2 + 8));
}

void set_sift_threads(int threads) {
  cv::setNumThreads(threads <= 0 ? -1 : threads);
}

}  // namespace cloudforge
