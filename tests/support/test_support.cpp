#include "support/test_support.hpp"

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace cloudforge::test {

std::optional<std::string> data_file(const std::string& relative) {
  const char* root = std::getenv("CLOUDFORGE_DATA");
  if (root == nullptr || *root == '\0') return std::nullopt;
  const std::filesystem::path p = std::filesystem::path(root) / relative;
  if (!std::filesystem::exists(p)) return std::nullopt;
  return p.string();
}

TempDir::TempDir() {
  std::random_device rd;
  const auto base = std::filesystem::temp_directory_path();
  for (;;) {
    path_ = base / ("cloudforge-test-" + std::to_string(rd()));
    if (std::filesystem::create_directory(path_)) break;
  }
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::permissions(path_, std::filesystem::perms::owner_all,
                               std::filesystem::perm_options::add, ec);
  std::filesystem::remove_all(path_, ec);
}

PointCloud random_cloud(std::size_t n, std::uint32_t seed, bool with_attributes) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coord(-10.0f, 10.0f);
  std::uniform_int_distribution<int> byte(0, 255);
  PointCloud cloud;
  cloud.points.resize(n);
  for (auto& p : cloud.points) p = {coord(rng), coord(rng), coord(rng)};
  if (with_attributes) {
    cloud.normals.resize(n);
    cloud.colors.resize(n);
    cloud.intensity.resize(n);
    Attribute& curvature = cloud.extra.add("curvature", ScalarType::Float32, 1, n);
    Attribute& label = cloud.extra.add("label", ScalarType::UInt16, 1, n);
    Attribute& hist = cloud.extra.add("hist", ScalarType::Float64, 3, n);
    for (std::size_t i = 0; i < n; ++i) {
      cloud.normals[i] = Eigen::Vector3f(coord(rng), coord(rng), coord(rng)).normalized();
      cloud.colors[i] = {static_cast<std::uint8_t>(byte(rng)), static_cast<std::uint8_t>(byte(rng)),
                         static_cast<std::uint8_t>(byte(rng))};
      cloud.intensity[i] = coord(rng) * 100.0f;
      curvature.set(i, 0, coord(rng) * 0.01);
      label.set(i, 0, byte(rng) * 200);
      for (int c = 0; c < 3; ++c) hist.set(i, c, static_cast<double>(coord(rng)) / 3.0);
    }
  }
  cloud.set_unorganized();
  return cloud;
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace cloudforge::test
