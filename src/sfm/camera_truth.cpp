// Strecha's camera files (the herzjesu / castle benchmarks), read strictly: nine lines of numbers.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>

#include <Eigen/SVD>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/image/image_io.hpp"
#include "cloudforge/sfm/camera_evaluation.hpp"
#include "io/atomic_file.hpp"
#include "io/text_scan.hpp"

namespace cloudforge {
namespace {

namespace fs = std::filesystem;
using io::detail::LineScanner;
using io::detail::parse_number;
using io::detail::split_tokens;

constexpr std::uintmax_t kMaxCameraFileBytes = 1 << 16;  // nine short lines; far more is not one
constexpr std::size_t kNumbersPerLine[] = {3, 3, 3, 3, 3, 3, 3, 3, 2};

std::string read_small_file(const std::string& path) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec) throw IoError(path, "cannot read: " + ec.message());
  if (size > kMaxCameraFileBytes) {
    throw IoError(path, std::to_string(size) +
                            " bytes is not a camera file (expected nine lines of numbers)");
  }
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) throw IoError(path, "cannot read");
  return text.str();
}

}  // namespace

TrueCamera read_strecha_camera(const std::string& path) {
  const std::string text = read_small_file(path);
  LineScanner lines(text);
  std::string_view line;
  std::vector<std::string_view> tokens;
  double v[9][3] = {};
  std::size_t row = 0;
  while (row < 9 && lines.next(line)) {
    split_tokens(line, tokens);
    if (tokens.empty()) continue;
    const std::size_t want = kNumbersPerLine[row];
    const std::uint64_t at = lines.line_number();
    if (tokens.size() != want) {
      throw IoError(
          path, PositionKind::Line, at,
          "expected " + std::to_string(want) + " numbers, found " + std::to_string(tokens.size()));
    }
    for (std::size_t i = 0; i < want; ++i) {
      if (!parse_number(tokens[i], v[row][i]) || !std::isfinite(v[row][i])) {
        throw IoError(path, PositionKind::Line, at,
                      "'" + std::string(tokens[i]) + "' is not a finite number");
      }
    }
    ++row;
  }
  if (row < 9) {
    throw IoError(path, "ends after " + std::to_string(row) +
                            " lines of numbers (expected 9: K, distortion, R, centre, size)");
  }
  TrueCamera camera;
  camera.name = fs::path(path).stem().string();  // NNNN.jpg.camera -> NNNN.jpg
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      camera.intrinsics(i, j) = v[i][j];
      r(i, j) = v[4 + i][j];
    }
  }
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-3 || r.determinant() < 0) {
    throw IoError(path, PositionKind::Line, 5, "lines 5-7 are not a rotation matrix");
  }
  const Eigen::Vector3d centre(v[7][0], v[7][1], v[7][2]);
  if (v[8][0] < 1 || v[8][1] < 1 || v[8][0] > 1e6 || v[8][1] > 1e6) {
    throw IoError(path, PositionKind::Line, 9, "the image size must be two positive pixel counts");
  }
  camera.width = static_cast<std::uint32_t>(v[8][0]);
  camera.height = static_cast<std::uint32_t>(v[8][1]);
  // x_cam = R^T (X - C): the world-to-camera rotation is R^T.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d world_to_camera = (svd.matrixU() * svd.matrixV().transpose()).transpose();
  camera.pose.rotation = Eigen::Quaterniond(world_to_camera).normalized();
  camera.pose.translation = -(camera.pose.rotation * centre);
  return camera;
}

void write_strecha_camera(const std::string& path, const TrueCamera& camera) {
  std::string text;
  auto row = [&text](std::initializer_list<double> values) {
    bool first = true;
    for (double v : values) {
      if (!first) text += ' ';
      io::detail::append_number(text, v);
      first = false;
    }
    text += '\n';
  };
  const Eigen::Matrix3d& k = camera.intrinsics;
  for (int i = 0; i < 3; ++i) row({k(i, 0), k(i, 1), k(i, 2)});
  row({0, 0, 0});
  const Eigen::Matrix3d r = camera.pose.rotation.toRotationMatrix().transpose();  // R = R_wc^T
  for (int i = 0; i < 3; ++i) row({r(i, 0), r(i, 1), r(i, 2)});
  const Eigen::Vector3d c = camera.pose.centre();
  row({c.x(), c.y(), c.z()});
  row({static_cast<double>(camera.width), static_cast<double>(camera.height)});
  io::detail::AtomicFile file(path);
  file.write(text);
  file.commit();
}

std::vector<TrueCamera> write_photo_scene_folder(const std::string& folder,
                                                 const PhotoSceneOptions& options) {
  const fs::path dir(folder), truth_dir = dir / "gt_cameras";
  std::error_code ec;
  fs::create_directories(truth_dir, ec);
  if (ec) throw IoError(truth_dir.string(), "cannot create the folder: " + ec.message());
  const PinholeIntrinsics k = photo_scene_intrinsics(options);
  const auto poses = photo_scene_world_to_camera(options);
  std::vector<TrueCamera> truth;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "view_%02zu.png", i);
    write_image((dir / name).string(), render_photo_scene(options, poses[i]));
    TrueCamera camera;
    camera.name = name;
    camera.pose.rotation = Eigen::Quaterniond(poses[i].linear());
    camera.pose.translation = poses[i].translation();
    camera.intrinsics = k.matrix();
    camera.width = k.width;
    camera.height = k.height;
    write_strecha_camera((truth_dir / (std::string(name) + ".camera")).string(), camera);
    truth.push_back(std::move(camera));
  }
  std::string text;
  const Eigen::Matrix3d m = k.matrix();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      io::detail::append_number(text, m(r, c));
      text += c < 2 ? ' ' : '\n';
    }
  }
  io::detail::AtomicFile file((dir / "K.txt").string());
  file.write(text);
  file.commit();
  return truth;
}

std::vector<TrueCamera> read_strecha_cameras(const std::string& folder) {
  std::vector<std::string> paths;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (entry.path().extension() == ".camera" && entry.is_regular_file()) {
      paths.push_back(entry.path().string());
    }
  }
  if (ec) throw IoError(folder, "cannot list: " + ec.message());
  if (paths.empty()) throw IoError(folder, "holds no .camera file");
  std::sort(paths.begin(), paths.end());
  std::vector<TrueCamera> cameras;
  for (const auto& p : paths) cameras.push_back(read_strecha_camera(p));
  return cameras;
}

}  // namespace cloudforge
