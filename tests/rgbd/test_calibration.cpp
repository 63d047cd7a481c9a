// Calibration files: PCL's grabber XML and Open3D's intrinsic JSON, read and validated; every
// bad file names itself and the field.
#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/rgbd/intrinsics.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

namespace {

const std::string kXml =
    "<?xml version=\"1.0\"?>\n<!-- a comment -->\n<rgb>\n  <focal_length_x>520.5</focal_length_x>\n"
    "  <focal_length_y>521</focal_length_y>\n  <principal_point_x>319.5</principal_point_x>\n"
    "  <principal_point_y>239.5</principal_point_y>\n</rgb>\n<depth>\n"
    "  <focal_length_x>525</focal_length_x>\n  <focal_length_y>526</focal_length_y>\n"
    "  <principal_point_x>320</principal_point_x>\n  <principal_point_y>240</principal_point_y>\n"
    "  <z_multiplication_factor>0.001</z_multiplication_factor>\n</depth>\n";

const std::string kJson =
    R"({"width": 640, "height": 480, "intrinsic_matrix": [525, 0, 0, 0, 526, 0, 319.5, 239.5, 1]})";

std::string error_of(const std::string& text, const CalibrationReadOptions& options = {}) {
  try {
    parse_rgbd_calibration(text, "calib.txt", options);
  } catch (const IoError& e) {
    EXPECT_EQ(e.file(), "calib.txt");
    return e.what();
  }
  ADD_FAILURE() << "no IoError for:\n" << text;
  return {};
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  s.replace(s.find(from), from.size(), to);
  return s;
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

}  // namespace

TEST(RgbdCalibration, ReadsBothSectionsOfTheXml) {
  const RgbdCalibration c =
      parse_rgbd_calibration(kXml, "calib.xml", {.width = 640, .height = 480});
  EXPECT_EQ(c.depth.fx, 525);
  EXPECT_EQ(c.depth.fy, 526);
  EXPECT_EQ(c.depth.cx, 320);
  EXPECT_EQ(c.depth.cy, 240);
  EXPECT_EQ(c.depth.width, 640u);
  EXPECT_EQ(c.depth.height, 480u);
  ASSERT_TRUE(c.colour.has_value());
  EXPECT_EQ(c.colour->fx, 520.5);
  EXPECT_EQ(c.colour->cx, 319.5);
  ASSERT_TRUE(c.depth_scale.has_value());
  EXPECT_EQ(*c.depth_scale, 0.001);
}

TEST(RgbdCalibration, XmlWithoutSizeOrColourOrScale) {
  const std::string depth_only = kXml.substr(kXml.find("<depth>"));
  const RgbdCalibration c = parse_rgbd_calibration(replace(depth_only,
                                                           "  <z_multiplication_factor>0.001"
                                                           "</z_multiplication_factor>\n",
                                                           ""),
                                                   "d.xml");
  EXPECT_EQ(c.depth.width, 0u);
  EXPECT_FALSE(c.colour.has_value());
  EXPECT_FALSE(c.depth_scale.has_value());
  // Sections under one wrapping element are found too.
  EXPECT_EQ(parse_rgbd_calibration("<camera>" + depth_only + "</camera>", "w.xml").depth.fx, 525);
}

TEST(RgbdCalibration, XmlErrorsNameTheFieldAndLine) {
  std::string message = error_of(replace(kXml, "  <focal_length_y>526</focal_length_y>\n", ""));
  EXPECT_TRUE(contains(message, "calib.txt:9: <depth> has no <focal_length_y>")) << message;
  message = error_of(replace(kXml, "<focal_length_x>525<", "<focal_length_x>52x<"));
  EXPECT_TRUE(contains(message, ":10: <focal_length_x> '52x' is not a finite number")) << message;
  message = error_of(replace(kXml, ">525<", ">-525<"));
  EXPECT_TRUE(contains(message, "fx must be a focal length in [1e-3, 1e8] pixels")) << message;
  // Finite but no focal length: float points would be infinite (1e-308) or all zero (1e308).
  for (const char* f : {">1e-308<", ">1e308<"}) {
    message = error_of(replace(kXml, ">525<", f));
    EXPECT_TRUE(contains(message, "fx must be a focal length")) << message;
  }
  message = error_of(kXml, {.width = 300, .height = 480});
  EXPECT_TRUE(contains(message, ":9: <depth>: cx 320 is outside the image [0, 300)")) << message;
  message = error_of(replace(kXml, "0.001<", "0<"));
  EXPECT_TRUE(contains(message, "z_multiplication_factor> must be > 0")) << message;
  EXPECT_TRUE(contains(error_of(kXml.substr(0, kXml.find("<depth>"))), "no <depth> section"));
  EXPECT_TRUE(contains(error_of(replace(kXml, "</depth>", "</dept>")), "</dept> closes <depth>"));
  EXPECT_TRUE(contains(error_of(replace(kXml, "</depth>", "")), "never closed"));
  EXPECT_TRUE(contains(error_of(std::string(100, '<')), "calib.txt"));
  std::string deep;
  for (int i = 0; i < 100; ++i) deep += "<a>";
  EXPECT_TRUE(contains(error_of(deep), "nested deeper"));
  EXPECT_TRUE(contains(error_of("   "), "empty file"));
  EXPECT_TRUE(contains(error_of("fx=525"), "neither XML"));
}

TEST(RgbdCalibration, ReadsOpen3dJsonColumnMajor) {
  const RgbdCalibration c = parse_rgbd_calibration(kJson, "o3d.json");
  EXPECT_EQ(c.depth.width, 640u);
  EXPECT_EQ(c.depth.height, 480u);
  EXPECT_EQ(c.depth.fx, 525);
  EXPECT_EQ(c.depth.fy, 526);
  EXPECT_EQ(c.depth.cx, 319.5);
  EXPECT_EQ(c.depth.cy, 239.5);
  EXPECT_FALSE(c.colour.has_value());
  EXPECT_FALSE(c.depth_scale.has_value());
}

TEST(RgbdCalibration, JsonErrorsNameTheField) {
  EXPECT_TRUE(contains(error_of(kJson, {.width = 320}), "\"width\" is 640, the image's is 320"));
  EXPECT_TRUE(contains(error_of(replace(kJson, "\"height\": 480", "\"height\": -1")),
                       "\"height\" must be a positive integer"));
  EXPECT_TRUE(contains(error_of(replace(kJson, "\"width\": 640, ", "")), "no \"width\""));
  EXPECT_TRUE(contains(error_of(replace(kJson, "0, 526", "2, 526")),
                       "\"intrinsic_matrix\"[3] must be 0 (no skew)"));
  EXPECT_TRUE(contains(error_of(replace(kJson, ", 1]", ", 2]")), "\"intrinsic_matrix\"[8]"));
  EXPECT_TRUE(contains(error_of(replace(kJson, ", 1]", "]")), "must hold 9 numbers"));
  EXPECT_TRUE(contains(error_of(replace(kJson, "319.5", "700")), "cx 700 is outside"));
  EXPECT_TRUE(contains(error_of(replace(kJson, "[525", "[\"525\"")), "[0] is not a number"));
  EXPECT_TRUE(contains(error_of("{\"width\": "), "invalid JSON"));
}

TEST(RgbdCalibration, CheckIntrinsics) {
  PinholeIntrinsics k{.width = 0, .height = 0, .fx = 500, .fy = 500, .cx = 10, .cy = 10};
  EXPECT_NO_THROW(check_intrinsics(k, 20, 20, "intrinsics"));
  EXPECT_THROW(check_intrinsics(k, 10, 20, "intrinsics"), InvalidArgument);  // cx == width
  k.width = 30;
  k.height = 20;
  try {
    check_intrinsics(k, 20, 20, "colour_intrinsics");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.option(), "colour_intrinsics");
  }
  k.fy = std::nan("");
  EXPECT_THROW(check_intrinsics(k, 0, 0, "intrinsics"), InvalidArgument);
}

TEST(RgbdCalibration, ReadsTheSharedGrabberIntrinsics) {
  CLOUDFORGE_REQUIRE_DATA(path, "rgbd/intrinsics.xml");
  const RgbdCalibration c = read_rgbd_calibration(path, {.width = 640, .height = 480});
  EXPECT_EQ(c.depth.fx, 525);
  EXPECT_EQ(c.depth.cy, 240);
  EXPECT_EQ(c.colour->fy, 525);
  EXPECT_EQ(c.depth_scale.value_or(0), 0.001);
  EXPECT_THROW(read_rgbd_calibration(path + ".missing"), IoError);
}

TEST(RgbdCalibration, AFieldOrSectionGivenTwiceIsRefused) {
  // XML: the repeat's line and the first's.
  std::string message = error_of(replace(kXml, "  <focal_length_y>526</focal_length_y>\n",
                                         "  <focal_length_y>526</focal_length_y>\n"
                                         "  <focal_length_y>600</focal_length_y>\n"));
  EXPECT_TRUE(contains(message, "<focal_length_y> appears twice (also line 11)")) << message;
  EXPECT_TRUE(contains(message, "calib.txt:12:")) << message;
  message = error_of(kXml + "<depth><focal_length_x>1</focal_length_x></depth>\n");
  EXPECT_TRUE(contains(message, "<depth> appears twice")) << message;
  // JSON: nlohmann would keep the last silently.
  message = error_of(replace(kJson, "\"height\": 480", "\"height\": 480, \"width\": 320"));
  EXPECT_TRUE(contains(message, "\"width\" appears twice")) << message;
}
