#pragma once
// Reads tests/fixtures/pcl_fpfh_reference.txt (PCL 1.13's FPFH / PFH rows on bun0.pcd).
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace cloudforge::test {

struct PclFeatureRow {
  std::size_t index = 0;
  std::size_t neighbours = 0;
  std::vector<float> values;
};

struct PclFeatureFixture {
  double fpfh_radius = 0, pfh_radius = 0;
  std::vector<PclFeatureRow> fpfh, pfh;
};

inline PclFeatureFixture read_pcl_feature_fixture() {
  PclFeatureFixture f;
  std::ifstream in(std::string(CLOUDFORGE_FIXTURES_DIR) + "/pcl_fpfh_reference.txt");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    std::string kind;
    s >> kind;
    if (kind == "points") {
      std::string key;
      std::size_t n;
      s >> n >> key >> f.fpfh_radius >> key >> f.pfh_radius;
      continue;
    }
    PclFeatureRow row;
    s >> row.index >> row.neighbours;
    float v;
    while (s >> v) row.values.push_back(v);
    (kind == "fpfh" ? f.fpfh : f.pfh).push_back(std::move(row));
  }
  return f;
}

}  // namespace cloudforge::test
