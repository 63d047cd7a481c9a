// K.txt, the downscaling maths, and loading a photograph as grey or RGB at its scaled size.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "sfm/feat_opencv.hpp"

#include "cloudforge/core/error.hpp"
#include "cloudforge/sfm/image_set.hpp"

namespace cloudforge {
namespace {

// Any image read_image gives, as 8 bits per sample (16-bit: nearest of v / 257; float: [0, 1]).
cv::Mat as_8bit(const Image& image, const std::string& path) {
  const int rows = static_cast<int>(image.height), cols = static_cast<int>(image.width);
  const int ch = static_cast<int>(image.channels);
  cv::Mat out(rows, cols, CV_8UC(ch));
  const std::size_t n = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols) *
                        static_cast<std::size_t>(ch);
  std::uint8_t* dst = out.ptr<std::uint8_t>();
  switch (image.type) {
    case PixelType::UInt8:
      std::copy_n(reinterpret_cast<const std::uint8_t*>(image.data.data()), n, dst);
      break;
    case PixelType::UInt16: {
      const auto* src = reinterpret_cast<const std::uint16_t*>(image.data.data());
      for (std::size_t i = 0; i < n; ++i)
        dst[i] = static_cast<std::uint8_t>((src[i] + 128u) / 257u);
      break;
    }
    case PixelType::Float32: {
      const auto* src = reinterpret_cast<const float*>(image.data.data());
      for (std::size_t i = 0; i < n; ++i) {
        const float v = std::isfinite(src[i]) ? std::clamp(src[i], 0.0f, 1.0f) : 0.0f;
        dst[i] = static_cast<std::uint8_t>(std::lround(v * 255.0f));
      }
      break;
    }
  }
  if (ch < 1 || ch > 4) throw IoError(path, "unexpected channel count");
  return out;
}

}  // namespace

Eigen::Matrix3d read_k_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError(path, "cannot open the K file");
  std::vector<double> values;
  std::string line;
  std::uint64_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::string word;
    while (words >> word) {
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(word.c_str(), &end);
      if (end != word.c_str() + word.size() || errno == ERANGE || !std::isfinite(v)) {
        throw IoError(path, PositionKind::Line, line_no, "expected a number, got '" + word + "'");
      }
      if (values.size() == 9) {
        throw IoError(path, PositionKind::Line, line_no, "more than 9 numbers (a 3x3 matrix)");
      }
      values.push_back(v);
    }
  }
  if (values.size() != 9) {
    throw IoError(path,
                  "expected a 3x3 matrix (9 numbers), found " + std::to_string(values.size()));
  }
  Eigen::Matrix3d k;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) k(r, c) = values[static_cast<std::size_t>(r * 3 + c)];
  }
  if (k(2, 0) != 0 || k(2, 1) != 0 || k(2, 2) != 1 || k(1, 0) != 0) {
    throw IoError(path, "not a camera matrix: expected [fx 0 cx; 0 fy cy; 0 0 1]");
  }
  if (!(k(0, 0) > 0) || !(k(1, 1) > 0)) throw IoError(path, "fx and fy must be positive");
  if (std::abs(k(0, 1)) > 1e-9 * k(0, 0)) {
    throw IoError(path, "a skewed camera matrix (K[0][1] != 0) is not supported");
  }
  return k;
}

void scaled_size(std::uint32_t width, std::uint32_t height, std::uint32_t max_size,
                 std::uint32_t& scaled_width, std::uint32_t& scaled_height) {
  scaled_width = width;
  scaled_height = height;
  const std::uint32_t longest = std::max(width, height);
  if (max_size == 0 || longest <= max_size) return;
  // The long side becomes max_size exactly, the short one its share, truncated as COLMAP does.
  const auto shorter = [&](std::uint32_t side) {
    return std::max<std::uint32_t>(
        1, static_cast<std::uint32_t>(static_cast<std::uint64_t>(side) * max_size / longest));
  };
  scaled_width = width == longest ? max_size : shorter(width);
  scaled_height = width == longest ? shorter(height) : max_size;
}

SfmCamera scale_camera(const SfmCamera& camera, std::uint32_t new_width, std::uint32_t new_height) {
  if (camera.width == 0 || camera.height == 0 || new_width == 0 || new_height == 0) {
    throw InvalidArgument("scale_camera", "image sizes must be positive");
  }
  SfmCamera out = camera;
  out.width = new_width;
  out.height = new_height;
  const double sx = static_cast<double>(new_width) / camera.width;
  const double sy = static_cast<double>(new_height) / camera.height;
  auto& p = out.params;
  const auto need = [&](std::size_t n) {
    if (p.size() < n) throw InvalidArgument("scale_camera", "too few camera parameters");
  };
  switch (camera.model) {
    case CameraModel::SimplePinhole:
    case CameraModel::SimpleRadial:
    case CameraModel::Radial:
      need(3);
      p[0] *= (sx + sy) / 2;  // one focal length for both axes (COLMAP's Camera::Rescale)
      p[1] *= sx;
      p[2] *= sy;
      break;
    case CameraModel::Pinhole:
    case CameraModel::OpenCV:
      need(4);
      p[0] *= sx;
      p[1] *= sy;
      p[2] *= sx;
      p[3] *= sy;
      break;
  }
  return out;
}

Image load_sfm_image(const ImageSet& set, std::size_t index, SfmImageColor color) {
  if (index >= set.images.size()) {
    throw InvalidArgument("index", std::to_string(index) + " is past the image set's " +
                                       std::to_string(set.images.size()) + " images");
  }
  const ImageSetEntry& e = set.images[index];
  const Image raw = read_image(e.path);
  if (raw.width != e.width || raw.height != e.height) {
    throw IoError(e.path, "decodes to " + std::to_string(raw.width) + " x " +
                              std::to_string(raw.height) + " but its header said " +
                              std::to_string(e.width) + " x " + std::to_string(e.height));
  }
  cv::Mat m = as_8bit(raw, e.path);
  const int ch = m.channels();
  cv::Mat converted;
  if (color == SfmImageColor::Grey) {
    if (ch == 1) converted = m;
    if (ch == 2) cv::extractChannel(m, converted, 0);
    if (ch == 3) cv::cvtColor(m, converted, cv::COLOR_RGB2GRAY);
    if (ch == 4) cv::cvtColor(m, converted, cv::COLOR_RGBA2GRAY);
  } else {
    if (ch == 1) cv::cvtColor(m, converted, cv::COLOR_GRAY2RGB);
    if (ch == 2) {
      cv::Mat g;
      cv::extractChannel(m, g, 0);
      cv::cvtColor(g, converted, cv::COLOR_GRAY2RGB);
    }
    if (ch == 3) converted = m;
    if (ch == 4) cv::cvtColor(m, converted, cv::COLOR_RGBA2RGB);
  }
  if (e.scaled_width != e.width || e.scaled_height != e.height) {
    cv::Mat small;
    cv::resize(converted, small,
               cv::Size(static_cast<int>(e.scaled_width), static_cast<int>(e.scaled_height)), 0, 0,
               cv::INTER_AREA);
    converted = small;
  }
  const std::uint32_t out_ch = color == SfmImageColor::Grey ? 1 : 3;
  Image out = Image::make(e.scaled_width, e.scaled_height, out_ch, PixelType::UInt8);
  for (int r = 0; r < converted.rows; ++r) {
    std::copy_n(converted.ptr<std::uint8_t>(r), out.row_bytes(),
                reinterpret_cast<std::uint8_t*>(out.data.data()) +
                    static_cast<std::size_t>(r) * out.row_bytes());
  }
  return out;
}

}  // namespace cloudforge
