// Our PCD reader against what PCL 1.13 reads from the same real files
// (tests/fixtures/pcl_reference.txt, made by tools/pcl_reference/make_fixture.sh).
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>

#include "cloudforge/io/pcd/pcd.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

namespace {

struct ReferenceFile {
  std::string name;
  std::uint32_t width = 0, height = 0;
  std::size_t points = 0, finite = 0;
  double sum[3] = {0, 0, 0};
  std::vector<std::string> point_lines;
};

std::vector<ReferenceFile> load_reference() {
  std::ifstream in(std::string(CLOUDFORGE_FIXTURES_DIR) + "/pcl_reference.txt");
  std::vector<ReferenceFile> files;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string key;
    s >> key;
    if (key == "file") {
      ReferenceFile f;
      std::string w;
      s >> f.name >> w >> f.width >> w >> f.height >> w >> f.points >> w >> f.finite >> w >>
          f.sum[0] >> f.sum[1] >> f.sum[2];
      files.push_back(f);
    } else if (key == "point" && !files.empty()) {
      files.back().point_lines.push_back(line);
    }
  }
  return files;
}

// The value our cloud holds for a PCL field name (rgb/rgba as packed bits).
double our_value(const PointCloud& c, std::size_t i, const std::string& field, std::size_t k) {
  const char* names[] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    if (field == names[a]) return c.points[i][a];
    if (field == std::string("normal_") + names[a] && c.has_normals()) return c.normals[i][a];
  }
  if (field == "intensity" && c.has_intensity()) return c.intensity[i];
  if (const Attribute* a = c.extra.find(field)) return a->get(i, k);
  ADD_FAILURE() << "field " << field << " missing from our cloud";
  return 0;
}

std::uint32_t our_packed_color(const PointCloud& c, std::size_t i) {
  const Rgb8 rgb = c.colors[i];
  const Attribute* alpha = c.extra.find("alpha");
  const std::uint32_t a = alpha ? static_cast<std::uint32_t>(alpha->get(i)) : 255u;
  return a << 24 | std::uint32_t{rgb.r} << 16 | std::uint32_t{rgb.g} << 8 | rgb.b;
}

void compare_point(const PointCloud& cloud, const std::string& line, const std::string& file) {
  std::istringstream s(line);
  std::string word;
  std::size_t index = 0;
  s >> word >> index;
  ASSERT_LT(index, cloud.size());
  while (s >> word) {
    const std::size_t eq = word.find('=');
    std::string field = word.substr(0, eq);
    const std::string value = word.substr(eq + 1);
    std::size_t k = 0;
    if (const std::size_t br = field.find('['); br != std::string::npos) {
      k = std::stoul(field.substr(br + 1));
      field = field.substr(0, br);
    }
    if (value[0] == 'u') {  // packed colour bits
      ASSERT_TRUE(cloud.has_colors()) << file;
      const std::uint32_t expected = static_cast<std::uint32_t>(std::stoul(value.substr(1)));
      const std::uint32_t ours = our_packed_color(cloud, index);
      // An `rgb` field's top byte is not colour; only `rgba` carries alpha.
      const std::uint32_t mask = field == "rgba" ? 0xffffffffu : 0x00ffffffu;
      EXPECT_EQ(ours & mask, expected & mask) << file << " point " << index << " " << field;
      continue;
    }
    const double ours = our_value(cloud, index, field, k);
    if (value == "nan") {
      EXPECT_TRUE(std::isnan(ours)) << file << " point " << index << " " << field;
    } else {
      EXPECT_EQ(ours, std::stod(value)) << file << " point " << index << " " << field;
    }
  }
}

}  // namespace

TEST(PcdRealData, EveryFileMatchesWhatPclReads) {
  CLOUDFORGE_REQUIRE_DATA(root_marker, "clouds/bun0.pcd");
  const std::vector<ReferenceFile> reference = load_reference();
  ASSERT_GE(reference.size(), 17u) << "fixture missing or truncated";
  for (const ReferenceFile& ref : reference) {
    SCOPED_TRACE(ref.name);
    auto path = test::data_file("clouds/" + ref.name);
    if (!path) path = test::data_file("rgbd/" + ref.name);
    ASSERT_TRUE(path.has_value()) << ref.name << " not found under CLOUDFORGE_DATA";
    FileDescription description;
    const PointCloud cloud = read_pcd(*path, &description);
    EXPECT_EQ(cloud.size(), ref.points);
    EXPECT_EQ(cloud.width, ref.width);
    EXPECT_EQ(cloud.height, ref.height);
    EXPECT_EQ(cloud.is_organized(), ref.height > 1);
    EXPECT_EQ(count_finite(cloud), ref.finite);
    double sum[3] = {0, 0, 0};
    for (const auto& p : cloud.points) {
      if (!is_finite(p)) continue;
      for (int a = 0; a < 3; ++a) sum[a] += p[a];
    }
    for (int a = 0; a < 3; ++a) EXPECT_EQ(sum[a], ref.sum[a]) << "axis " << a;
    for (const std::string& line : ref.point_lines) compare_point(cloud, line, ref.name);
  }
}

TEST(PcdRealData, OrganizedTableSceneHasColoursAndViewpoint) {
  CLOUDFORGE_REQUIRE_DATA(path, "clouds/table_scene_mug_stereo_textured.pcd");
  FileDescription d;
  const PointCloud cloud = read_pcd(path, &d);
  EXPECT_EQ(d.encoding, Encoding::Compressed);
  ASSERT_EQ(cloud.width, 640u);
  ASSERT_EQ(cloud.height, 480u);
  EXPECT_TRUE(cloud.has_colors());
  // VIEWPOINT 0 0 0 0 1 0 0: a half turn about x.
  const Eigen::Matrix3f r = cloud.sensor_pose.linear();
  EXPECT_NEAR(r(1, 1), -1.0f, 1e-6);
  EXPECT_NEAR(r(2, 2), -1.0f, 1e-6);
  EXPECT_NEAR(r(0, 0), 1.0f, 1e-6);
}

TEST(PcdRealData, RoundTripsOfRealFilesAreExact) {
  CLOUDFORGE_REQUIRE_DATA(path, "clouds/milk_cartoon_all_small_clorox.pcd");
  test::TempDir dir;
  const PointCloud original = read_pcd(path);
  for (Encoding e : {Encoding::Binary, Encoding::Compressed, Encoding::Ascii}) {
    const std::string out = dir.file("copy.pcd");
    write_pcd(out, original, {.encoding = e});
    const PointCloud again = read_pcd(out);
    EXPECT_TRUE(again.identical_to(original)) << encoding_name(e);
  }
}
