#pragma once
// SIFT keypoints and descriptors (OpenCV 4.6's SIFT) with COLMAP's defaults where they map, as
// RootSIFT quantised to 8 bits like COLMAP (L1-normalise, square root, x512, clamp to 255).
//
// Mapping to COLMAP's SiftExtraction options: max_num_features, octave_resolution (OpenCV's
// nOctaveLayers), peak_threshold (OpenCV's contrastThreshold = peak_threshold *
// octave_resolution, both thresholds on |DoG| of an image in [0, 1]), edge_threshold (same
// meaning). OpenCV always starts at octave -1 (the image upsampled 2x, COLMAP's first_octave -1)
// and uses every octave down to about 8 pixels; one orientation per histogram peak above 80%
// (COLMAP: at most 2 per keypoint). Keypoints are in COLMAP's pixel convention (the top-left
// pixel's centre is (0.5, 0.5)).
//
// Deterministic whatever the thread count: keypoints are sorted by (response desc, x, y, scale,
// orientation) and the first max_num_features kept. Thread-safe: each call owns its detector, so
// images may be extracted in parallel (tested). Debian's OpenCV 4.6 runs its internal loops on
// oneTBB, the project's backend, so they share its worker pool and thread limit.
//
// Memory: OpenCV builds the whole pyramid of the 2x-upsampled image in float, about 240 bytes
// per input pixel at peak (1.6 GB for 3200 x 2133); sift_peak_bytes gives the estimate so a
// caller can bound how many images it extracts at once.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "cloudforge/core/image.hpp"

namespace cloudforge {

inline constexpr std::size_t kSiftDescriptorSize = 128;

struct SiftOptions {
  std::size_t max_num_features = 8192;  // keypoints kept per image (strongest first), >= 1
  int octave_resolution = 3;            // DoG levels per octave, 1..8
  double peak_threshold = 0.02 / 3;     // |DoG| minimum, image in [0, 1] (COLMAP: 0.02 / 3)
  double edge_threshold = 10;           // principal-curvature ratio maximum, > 1
  double sigma = 1.6;                   // pixels, the base blur of each octave
  bool root_sift = true;                // RootSIFT (COLMAP's L1_ROOT); false: L2 as Lowe's
};

struct SiftKeypoint {
  float x = 0, y = 0;     // pixels, COLMAP's convention (top-left pixel centre (0.5, 0.5))
  float scale = 0;        // pixels, the keypoint's sigma in the input image (OpenCV's size / 2)
  float orientation = 0;  // radians in [0, 2 pi), from +x towards +y (clockwise on screen)
  float response = 0;     // |DoG| at the extremum (image in [0, 1])
};

struct SiftFeatures {
  std::vector<SiftKeypoint> keypoints;
  // kSiftDescriptorSize bytes per keypoint, row-major, in keypoint order.
  std::vector<std::uint8_t> descriptors;
  std::size_t size() const { return keypoints.size(); }
  const std::uint8_t* descriptor(std::size_t i) const {
    return descriptors.data() + i * kSiftDescriptorSize;
  }
};

// SIFT on an 8-bit grey image (1 channel; an RGB image is converted to grey first). Throws
// InvalidArgument for an empty image, a 16-bit or float image, or options out of range.
SiftFeatures extract_sift(const Image& image, const SiftOptions& options = {});

// Bytes extract_sift needs at peak for a width x height image (an estimate, within ~20%).
std::size_t sift_peak_bytes(std::uint32_t width, std::uint32_t height);

// OpenCV's own thread count inside one extract_sift call (cv::setNumThreads; 0 = OpenCV's
// default). A process-wide setting: call it before extracting, not concurrently with a call.
// Rarely needed: with OpenCV on oneTBB the project's thread limit already applies.
void set_sift_threads(int threads);

}  // namespace cloudforge
