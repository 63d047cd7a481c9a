// XYZ / CSV text codec: column rules, exact round trips, chunked parsing, bad input.
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/text/xyz.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;
using cloudforge::test::TempDir;

namespace {

PointCloud parse_text(const std::string& text, FileDescription* description = nullptr,
                      std::string_view name = "mem.xyz") {
  const auto* data = reinterpret_cast<const std::byte*>(text.data());
  return parse_xyz(std::span<const std::byte>(data, text.size()), name, description);
}

std::string parse_error(const std::string& text, std::string_view name = "mem.xyz") {
  try {
    parse_text(text, nullptr, name);
  } catch (const IoError& e) {
    return e.what();
  }
  return "";
}

template <typename T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void expect_core_arrays_bit_exact(const PointCloud& back, const PointCloud& cloud) {
  EXPECT_TRUE(same_bits(back.points, cloud.points));
  EXPECT_TRUE(same_bits(back.normals, cloud.normals));
  EXPECT_EQ(back.colors, cloud.colors);
  EXPECT_TRUE(same_bits(back.intensity, cloud.intensity));
  EXPECT_EQ(back.width, cloud.width);
  EXPECT_EQ(back.height, cloud.height);
}

// Extra fields come back as float32, multi-valued ones split into name_0, name_1, ...
void expect_extras_as_float32(const PointCloud& back, const PointCloud& cloud) {
  const Attribute* curvature = back.extra.find("curvature");
  const Attribute* label = back.extra.find("label");
  ASSERT_TRUE(curvature && label && back.extra.find("hist_0") && back.extra.find("hist_2"));
  EXPECT_EQ(back.extra.size(), 5u);
  EXPECT_EQ(curvature->type, ScalarType::Float32);
  EXPECT_EQ(curvature->bytes, cloud.extra.find("curvature")->bytes);  // float32 stays exact
  const Attribute& hist = *cloud.extra.find("hist");
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    EXPECT_EQ(label->get(i), cloud.extra.find("label")->get(i));
    for (std::size_t c = 0; c < 3; ++c) {
      const Attribute* column = back.extra.find("hist_" + std::to_string(c));
      EXPECT_FLOAT_EQ(static_cast<float>(column->get(i)), static_cast<float>(hist.get(i, c)));
    }
  }
}

}  // namespace

TEST(XyzRoundTrip, RandomCloudCoreArraysAreBitExact) {
  TempDir dir;
  const PointCloud cloud = test::random_cloud(3000, 11);
  write_xyz(dir.file("cloud.xyz"), cloud);
  const std::string text = test::read_bytes(dir.file("cloud.xyz"));
  EXPECT_TRUE(
      text.starts_with("# x y z nx ny nz r g b intensity curvature label hist_0 hist_1 hist_2\n"))
      << text.substr(0, 100);
  const PointCloud back = read_xyz(dir.file("cloud.xyz"));
  expect_core_arrays_bit_exact(back, cloud);
  expect_extras_as_float32(back, cloud);
}

TEST(XyzRoundTrip, CsvIsCommaSeparatedWithATitleRow) {
  TempDir dir;
  const PointCloud cloud = test::random_cloud(500, 12);
  write_xyz(dir.file("cloud.csv"), cloud);
  const std::string text = test::read_bytes(dir.file("cloud.csv"));
  EXPECT_TRUE(text.starts_with("x,y,z,nx,ny,nz,r,g,b,intensity,curvature,label,hist_0,"));
  EXPECT_EQ(text.find(' '), std::string::npos);
  const PointCloud back = read_xyz(dir.file("cloud.csv"));
  expect_core_arrays_bit_exact(back, cloud);
  expect_extras_as_float32(back, cloud);
}

TEST(XyzRoundTrip, CloudWithNormalsAndColorsIsIdentical) {
  TempDir dir;
  PointCloud cloud = test::random_cloud(2000, 13);
  cloud.intensity.clear();
  cloud.extra.clear();
  write_xyz(dir.file("nc.xyz"), cloud);
  EXPECT_TRUE(read_xyz(dir.file("nc.xyz")).identical_to(cloud));
  cloud.normals.clear();  // colours alone must not be mistaken for normals
  write_xyz(dir.file("c.xyz"), cloud);
  EXPECT_TRUE(read_xyz(dir.file("c.xyz")).identical_to(cloud));
}

TEST(XyzRoundTrip, PointsOnlyAndNonFiniteValues) {
  TempDir dir;
  PointCloud cloud = test::random_cloud(100, 14, /*with_attributes=*/false);
  const float inf = std::numeric_limits<float>::infinity();
  cloud.points[3] = {inf, -inf, std::numeric_limits<float>::denorm_min()};
  cloud.points[4] = {-0.0f, std::numeric_limits<float>::max(),
                     std::numeric_limits<float>::lowest()};
  write_xyz(dir.file("p.txt"), cloud);
  EXPECT_TRUE(read_xyz(dir.file("p.txt")).identical_to(cloud));
}

TEST(XyzRoundTrip, EmptyCloud) {
  TempDir dir;
  PointCloud empty;
  empty.set_unorganized();
  write_xyz(dir.file("e.xyz"), empty);
  EXPECT_EQ(test::read_bytes(dir.file("e.xyz")), "# x y z\n");
  EXPECT_TRUE(read_xyz(dir.file("e.xyz")).identical_to(empty));
}

TEST(XyzRoundTrip, OutputIsTheSameWhateverTheThreadCount) {
  TempDir dir;
  const PointCloud cloud = test::random_cloud(100000, 15);
  set_thread_limit(1);
  write_xyz(dir.file("one.xyz"), cloud);
  const PointCloud one = read_xyz(dir.file("one.xyz"));
  set_thread_limit(0);
  write_xyz(dir.file("all.xyz"), cloud);
  const PointCloud all = read_xyz(dir.file("all.xyz"));
  EXPECT_EQ(test::read_bytes(dir.file("one.xyz")), test::read_bytes(dir.file("all.xyz")));
  EXPECT_TRUE(one.identical_to(all));
  expect_core_arrays_bit_exact(all, cloud);
}

TEST(XyzRead, CsvHeaderWithUppercaseNames) {
  FileDescription description;
  const PointCloud cloud =
      parse_text("X,Y,Z,R,G,B\r\n1.5,2,3,255,0,7\r\n-1,-2,-3.25,1,2,3\r\n", &description, "a.csv");
  ASSERT_EQ(cloud.size(), 2u);
  EXPECT_EQ(cloud.points[0], Eigen::Vector3f(1.5f, 2, 3));
  EXPECT_EQ(cloud.points[1], Eigen::Vector3f(-1, -2, -3.25f));
  ASSERT_EQ(cloud.colors.size(), 2u);
  EXPECT_EQ(cloud.colors[0], (Rgb8{255, 0, 7}));
  EXPECT_EQ(cloud.colors[1], (Rgb8{1, 2, 3}));
  EXPECT_TRUE(cloud.normals.empty());
  ASSERT_EQ(description.fields.size(), 6u);
  EXPECT_EQ(description.fields[3].name, "r");
  EXPECT_EQ(description.fields[3].type, ScalarType::UInt8);
  EXPECT_EQ(description.format, FileFormat::Xyz);
  EXPECT_EQ(description.points, 2u);
}

TEST(XyzRead, FourColumnsAreIntensity) {
  const PointCloud cloud = parse_text("1 2 3 40.5\n4 5 6 -7\n");
  ASSERT_EQ(cloud.intensity.size(), 2u);
  EXPECT_EQ(cloud.intensity[0], 40.5f);
  EXPECT_EQ(cloud.intensity[1], -7.0f);
  EXPECT_TRUE(cloud.colors.empty() && cloud.normals.empty());
}

TEST(XyzRead, SixIntegerColumnsAreColorsAndSixFloatColumnsAreNormals) {
  const PointCloud colored = parse_text("1 2 3 255 128 0\n4 5 6 0 1 2\n");
  ASSERT_EQ(colored.colors.size(), 2u);
  EXPECT_TRUE(colored.normals.empty());
  EXPECT_EQ(colored.colors[0], (Rgb8{255, 128, 0}));
  const PointCloud normal = parse_text("1 2 3 0.0 0.6 0.8\n4 5 6 1 0 0\n");
  ASSERT_EQ(normal.normals.size(), 2u);
  EXPECT_TRUE(normal.colors.empty());
  EXPECT_EQ(normal.normals[0], Eigen::Vector3f(0.0f, 0.6f, 0.8f));
  // 300 is no colour byte, so the columns hold normals (unnormalized ones here).
  EXPECT_EQ(parse_text("1 2 3 300 0 0\n").normals.size(), 1u);
}

TEST(XyzRead, SevenAndNineColumns) {
  const PointCloud seven = parse_text("1 2 3 10 20 30 0.5\n");
  EXPECT_EQ(seven.colors[0], (Rgb8{10, 20, 30}));
  EXPECT_EQ(seven.intensity[0], 0.5f);
  // Leica .pts: a point count line, then x y z intensity r g b.
  const PointCloud pts = parse_text("2\n1 2 3 -500 10 20 30\n4 5 6 7 1 2 3\n", nullptr, "s.pts");
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_EQ(pts.intensity[0], -500.0f);
  EXPECT_EQ(pts.colors[1], (Rgb8{1, 2, 3}));
  const PointCloud nine = parse_text("1 2 3 0 0 1 10 20 30\n");
  EXPECT_EQ(nine.normals[0], Eigen::Vector3f(0, 0, 1));
  EXPECT_EQ(nine.colors[0], (Rgb8{10, 20, 30}));
}

TEST(XyzRead, FractionalColorsAreScaledFromTheUnitRange) {
  // One fractional value anywhere switches every colour in the file to 0..1.
  const PointCloud cloud = parse_text("# x y z r g b\n0 0 0 1 0 0\n1 1 1 0.5 0.2 1.0\n");
  ASSERT_EQ(cloud.colors.size(), 2u);
  EXPECT_EQ(cloud.colors[0], (Rgb8{255, 0, 0}));
  EXPECT_EQ(cloud.colors[1], (Rgb8{128, 51, 255}));
}

TEST(XyzRead, SynonymsAndUnknownColumns) {
  FileDescription description;
  const PointCloud cloud = parse_text(
      "//X;Y;Z;Normal_X;Normal_Y;Normal_Z;Red;Green;Blue;Scalar_Intensity;Quality;nx_only\n"
      "1;2;3;0;0;1;9;8;7;0.25;-4.5;6\n",
      &description);
  ASSERT_EQ(cloud.size(), 1u);
  EXPECT_EQ(cloud.normals[0], Eigen::Vector3f(0, 0, 1));
  EXPECT_EQ(cloud.colors[0], (Rgb8{9, 8, 7}));
  EXPECT_EQ(cloud.intensity[0], 0.25f);
  const Attribute* quality = cloud.extra.find("Quality");
  ASSERT_NE(quality, nullptr);
  EXPECT_EQ(quality->type, ScalarType::Float32);
  EXPECT_EQ(quality->get(0), -4.5);
  EXPECT_EQ(cloud.extra.find("nx_only")->get(0), 6.0);
  EXPECT_EQ(description.fields[3].name, "nx");
  EXPECT_EQ(description.fields[10].name, "Quality");
}

TEST(XyzRead, PartialNormalGroupStaysAsExtraFields) {
  const PointCloud cloud = parse_text("x y z nx ny\n1 2 3 4 5\n");
  EXPECT_TRUE(cloud.normals.empty());
  EXPECT_EQ(cloud.extra.find("nx")->get(0), 4.0);
  EXPECT_EQ(cloud.extra.find("ny")->get(0), 5.0);
}

TEST(XyzRead, CommentsBlankLinesAndMixedSeparators) {
  FileDescription description;
  const PointCloud cloud = parse_text(
      "# exported by a scanner\n\n# x y z i\n1\t2\t3\t4\n  \n// a comment\n5, 6, 7, 8\n"
      "# 1 2 3 4 is a comment too\n9;10;11;12\r\n",
      &description);
  ASSERT_EQ(cloud.size(), 3u);
  EXPECT_EQ(cloud.points[2], Eigen::Vector3f(9, 10, 11));
  EXPECT_EQ(cloud.intensity[1], 8.0f);
  ASSERT_EQ(description.comments.size(), 1u);
  EXPECT_EQ(description.comments[0], "exported by a scanner");
}

TEST(XyzRead, RowsOfOnlySeparatorsAreBlank) {
  const PointCloud cloud = parse_text(",;,\nx,y,z\n1,2,3\n , ,\n4,5,6\n", nullptr, "a.csv");
  ASSERT_EQ(cloud.size(), 2u);
  EXPECT_EQ(cloud.points[1], Eigen::Vector3f(4, 5, 6));
}

TEST(XyzRead, LargeFileKeepsOrderAndLineNumbersAcrossChunks) {
  std::string text = "# x y z intensity\n";
  const std::size_t n = 300000;  // several parse chunks
  for (std::size_t i = 0; i < n; ++i) {
    text += std::to_string(i) + " 0.5 -1 " + std::to_string(i % 7) + "\n";
    if (i % 1000 == 0) text += "\n# marker\n";
  }
  ASSERT_GT(text.size(), std::size_t{4} << 20);
  const PointCloud cloud = parse_text(text);
  ASSERT_EQ(cloud.size(), n);
  for (std::size_t i = 0; i < n; i += 997) {
    ASSERT_EQ(cloud.points[i].x(), static_cast<float>(i));
    ASSERT_EQ(cloud.intensity[i], static_cast<float>(i % 7));
  }
  // An error near the end reports its absolute line.
  std::size_t lines = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
  text += "1 2 3\n";
  EXPECT_NE(parse_error(text).find("mem.xyz:" + std::to_string(lines + 1) +
                                   ": expected 4 values, found 3"),
            std::string::npos)
      << parse_error(text);
}

TEST(XyzBadInput, MissingFile) {
  TempDir dir;
  try {
    read_xyz(dir.file("absent.xyz"));
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("no such file"), std::string::npos) << e.what();
  }
}

TEST(XyzBadInput, EmptyFileIsAnEmptyCloud) {
  TempDir dir;
  test::write_bytes(dir.file("empty.xyz"), "");
  const PointCloud cloud = read_xyz(dir.file("empty.xyz"));
  EXPECT_TRUE(cloud.empty());
  EXPECT_TRUE(cloud.normals.empty() && cloud.colors.empty() && cloud.extra.empty());
  EXPECT_TRUE(parse_text("\n\n# only comments\n").empty());
}

TEST(XyzBadInput, NonNumericValueNamesFileLineAndToken) {
  TempDir dir;
  const std::string path = dir.file("bad.xyz");
  test::write_bytes(path, "1 2 3\n4 5 6\n\n7 eight 9\n");
  try {
    read_xyz(path);
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.xyz:4:"), std::string::npos) << what;
    EXPECT_NE(what.find("'eight'"), std::string::npos) << what;
    EXPECT_EQ(e.position(), 4u);
  }
}

TEST(XyzBadInput, WrongColumnCount) {
  const std::string what = parse_error("# x y z nx ny nz\n1 2 3 0 0 1\n1 2 3 0 0\n", "file.xyz");
  EXPECT_NE(what.find("file.xyz:3: expected 6 values, found 5"), std::string::npos) << what;
  EXPECT_NE(parse_error("1 2 3\n1 2 3 4\n").find(":2: expected 3 values, found 4"),
            std::string::npos);
}

TEST(XyzBadInput, HeaderWithoutCoordinates) {
  EXPECT_NE(parse_error("a b c\n1 2 3\n").find("mem.xyz:1: the header line must name x, y and z"),
            std::string::npos);
}

TEST(XyzBadInput, UnknownColumnCountWithoutHeader) {
  EXPECT_NE(parse_error("\n1 2 3 4 5\n").find("mem.xyz:2: cannot tell what 5 columns"),
            std::string::npos);
}

TEST(XyzBadInput, ColorOutOfRangeAndDuplicateColumns) {
  EXPECT_NE(parse_error("x y z r g b\n1 2 3 1 2 256\n").find(":2: colour value 256"),
            std::string::npos);
  EXPECT_NE(parse_error("x y z X\n1 2 3 4\n").find(":1: column 'x' appears twice"),
            std::string::npos);
}

TEST(XyzBadInput, CancelledRead) {
  std::string text;
  for (int i = 0; i < 1000; ++i) text += "1 2 3\n";
  std::atomic<bool> cancel{true};
  Progress progress;
  progress.cancel = &cancel;
  const auto* data = reinterpret_cast<const std::byte*>(text.data());
  EXPECT_THROW(parse_xyz(std::span<const std::byte>(data, text.size()), "c.xyz", nullptr,
                         {.progress = progress}),
               Cancelled);
}

// Issue 11 #22: only .pts files start with a point-count line; elsewhere one integer on the first
// line is a one-column line, an error (no silent loss of that line).
TEST(XyzBadInput, SingleIntegerFirstLineIsNotSkippedOutsidePts) {
  const std::string text = "3\n1 2 3\n4 5 6\n";
  const std::string msg = parse_error(text);
  EXPECT_NE(msg.find("mem.xyz:1:"), std::string::npos) << msg;
  EXPECT_EQ(parse_error(text, "scan.txt").find("scan.txt:1:"), 0u);
  EXPECT_EQ(parse_text(text, nullptr, "scan.pts").size(), 2u);  // the documented .pts rule
}

// Issue 11 #11: control bytes from the file are printed escaped.
TEST(XyzBadInput, ControlBytesInTheMessageAreEscaped) {
  const std::string msg = parse_error("1 2 3\n4 \x1b[2Jowned\x07 6\n");
  EXPECT_EQ(msg.find('\x1b'), std::string::npos) << msg;
  EXPECT_NE(msg.find("\\x1b[2Jowned\\x07"), std::string::npos) << msg;
}
