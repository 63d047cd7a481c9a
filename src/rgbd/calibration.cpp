// Calibration files (PCL grabber XML, Open3D intrinsic JSON) and the intrinsics checks.
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/transform.hpp"
#include "cloudforge/io/format.hpp"
#include "cloudforge/rgbd/intrinsics.hpp"
#include "rgbd/xml_elements.hpp"

namespace cloudforge {
namespace {

using rgbd::detail::XmlElement;

constexpr std::size_t kMaxFileSize = 1 << 20;  // calibration files are a few hundred bytes

// The problem with `k` for a w x h image, or empty when it is fine (w or h 0: unknown).
std::string intrinsics_problem(const PinholeIntrinsics& k, std::uint32_t w, std::uint32_t h) {
  auto num = [](double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  };
  // Pixels; the points are computed in float, so 1e-308 gave infinite x and y, 1e308 zeros.
  constexpr double kMinFocal = 1e-3, kMaxFocal = 1e8;
  if (!(k.fx >= kMinFocal && k.fx <= kMaxFocal)) {
    return "fx must be a focal length in [1e-3, 1e8] pixels, got " + num(k.fx);
  }
  if (!(k.fy >= kMinFocal && k.fy <= kMaxFocal)) {
    return "fy must be a focal length in [1e-3, 1e8] pixels, got " + num(k.fy);
  }
  if (!std::isfinite(k.cx) || k.cx < 0 || (w > 0 && !(k.cx < w))) {
    return "cx " + num(k.cx) + " is outside the image" + (w > 0 ? " [0, " + num(w) + ")" : "");
  }
  if (!std::isfinite(k.cy) || k.cy < 0 || (h > 0 && !(k.cy < h))) {
    return "cy " + num(k.cy) + " is outside the image" + (h > 0 ? " [0, " + num(h) + ")" : "");
  }
  return {};
}

[[noreturn]] void fail(std::string_view name, std::size_t line, const std::string& message) {
  if (line > 0) throw IoError(std::string(name), PositionKind::Line, line, message);
  throw IoError(std::string(name), message);
}

// A calibration field given twice is a mistake (which one was meant?), never a silent pick.
void refuse_repeats(const std::vector<XmlElement>& elements, std::string_view name) {
  for (std::size_t i = 0; i < elements.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (elements[i].name == elements[j].name) {
        fail(name, elements[i].line,
             "<" + elements[i].name + "> appears twice (also line " +
                 std::to_string(elements[j].line) + ")");
      }
    }
  }
}

double xml_number(const XmlElement& section, const char* field, std::string_view name) {
  refuse_repeats(section.children, name);
  const XmlElement* e = section.child(field);
  if (e == nullptr) {
    fail(name, section.line, "<" + section.name + "> has no <" + field + ">");
  }
  double value = 0;
  const char* end = e->text.data() + e->text.size();
  const auto [ptr, ec] = std::from_chars(e->text.data(), end, value);
  if (e->text.empty() || ec != std::errc() || ptr != end || !std::isfinite(value)) {
    fail(name, e->line, "<" + std::string(field) + "> '" + e->text + "' is not a finite number");
  }
  return value;
}

PinholeIntrinsics xml_camera(const XmlElement& section, std::string_view name,
                             const CalibrationReadOptions& options) {
  PinholeIntrinsics k;
  k.width = options.width;
  k.height = options.height;
  k.fx = xml_number(section, "focal_length_x", name);
  k.fy = xml_number(section, "focal_length_y", name);
  k.cx = xml_number(section, "principal_point_x", name);
  k.cy = xml_number(section, "principal_point_y", name);
  const std::string problem = intrinsics_problem(k, k.width, k.height);
  if (!problem.empty()) fail(name, section.line, "<" + section.name + ">: " + problem);
  return k;
}

RgbdCalibration parse_xml(std::string_view text, std::string_view name,
                          const CalibrationReadOptions& options) {
  const auto roots = rgbd::detail::parse_xml_elements(text, std::string(name));
  const XmlElement *depth = nullptr, *rgb = nullptr;
  refuse_repeats(roots, name);
  for (const XmlElement& root : roots) {
    refuse_repeats(root.children, name);
    // Either the sections are the roots (PCL) or they sit under one wrapping element.
    for (const XmlElement* e : {&root, root.child("depth"), root.child("rgb")}) {
      if (e != nullptr && e->name == "depth" && depth == nullptr) depth = e;
      if (e != nullptr && e->name == "rgb" && rgb == nullptr) rgb = e;
    }
  }
  if (depth == nullptr) fail(name, 0, "no <depth> section");
  RgbdCalibration calibration;
  calibration.depth = xml_camera(*depth, name, options);
  if (rgb != nullptr) calibration.colour = xml_camera(*rgb, name, options);
  if (depth->child("z_multiplication_factor") != nullptr) {
    const double scale = xml_number(*depth, "z_multiplication_factor", name);
    if (!(scale > 0)) {
      fail(name, depth->child("z_multiplication_factor")->line,
           "<z_multiplication_factor> must be > 0 (metres per depth unit)");
    }
    calibration.depth_scale = scale;
  }
  return calibration;
}

std::uint32_t json_size(const nlohmann::json& j, const char* field, std::uint32_t expected,
                        std::string_view name) {
  if (!j.contains(field)) fail(name, 0, std::string("no \"") + field + "\"");
  const auto& v = j[field];
  if (!v.is_number_integer() || v.get<std::int64_t>() <= 0 ||
      v.get<std::int64_t>() > std::int64_t{UINT32_MAX}) {
    fail(name, 0, std::string("\"") + field + "\" must be a positive integer, got " + v.dump());
  }
  const auto size = static_cast<std::uint32_t>(v.get<std::int64_t>());
  if (expected != 0 && size != expected) {
    fail(name, 0,
         std::string("\"") + field + "\" is " + std::to_string(size) + ", the image's is " +
             std::to_string(expected));
  }
  return size;
}

RgbdCalibration parse_json(std::string_view text, std::string_view name,
                           const CalibrationReadOptions& options) {
  nlohmann::json j;
  std::string repeated;  // a top-level key given twice (nlohmann keeps the last silently)
  std::set<std::string> keys;
  auto track = [&](int depth, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    if (depth == 1 && event == nlohmann::json::parse_event_t::key && repeated.empty() &&
        !keys.insert(parsed.get<std::string>()).second) {
      repeated = parsed.get<std::string>();
    }
    return true;
  };
  try {
    j = nlohmann::json::parse(text, track);
  } catch (const nlohmann::json::exception& e) {
    fail(name, 0, std::string("invalid JSON: ") + e.what());
  }
  if (!repeated.empty()) fail(name, 0, "\"" + repeated + "\" appears twice");
  if (!j.is_object()) fail(name, 0, "not a JSON object");
  PinholeIntrinsics k;
  k.width = json_size(j, "width", options.width, name);
  k.height = json_size(j, "height", options.height, name);
  const auto& m = j.contains("intrinsic_matrix") ? j["intrinsic_matrix"] : nlohmann::json();
  if (!m.is_array() || m.size() != 9) fail(name, 0, "\"intrinsic_matrix\" must hold 9 numbers");
  double v[9];
  for (int i = 0; i < 9; ++i) {
    if (!m[i].is_number())
      fail(name, 0, "\"intrinsic_matrix\"[" + std::to_string(i) + "] is not a number");
    v[i] = m[i].get<double>();
  }
  // Column-major K = [fx 0 cx; 0 fy cy; 0 0 1]: fx, 0, 0, 0 (skew), fy, 0, cx, cy, 1.
  for (int i : {1, 2, 3, 5}) {
    if (v[i] != 0) {
      fail(name, 0,
           "\"intrinsic_matrix\"[" + std::to_string(i) + "] must be 0 (" +
               (i == 3 ? "no skew" : "a pinhole K, column-major") + ")");
    }
  }
  if (v[8] != 1) fail(name, 0, "\"intrinsic_matrix\"[8] must be 1");
  k.fx = v[0];
  k.fy = v[4];
  k.cx = v[6];
  k.cy = v[7];
  const std::string problem = intrinsics_problem(k, k.width, k.height);
  if (!problem.empty()) fail(name, 0, "\"intrinsic_matrix\": " + problem);
  RgbdCalibration calibration;
  calibration.depth = k;
  return calibration;
}

}  // namespace

RgbdCalibration parse_rgbd_calibration(std::string_view text, std::string_view name,
                                       const CalibrationReadOptions& options) {
  const std::size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) fail(name, 0, "empty file");
  if (text.size() > kMaxFileSize) fail(name, 0, "larger than a calibration file can be (1 MiB)");
  if (text[first] == '<') return parse_xml(text, name, options);
  if (text[first] == '{') return parse_json(text, name, options);
  fail(name, 0, "neither XML (PCL grabber) nor JSON (Open3D) calibration");
}

RgbdCalibration read_rgbd_calibration(const std::string& path,
                                      const CalibrationReadOptions& options) {
  check_regular_file(path);
  std::ifstream in(path, std::ios::binary);
  std::string text(kMaxFileSize + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw IoError(path, "cannot read");
  text.resize(static_cast<std::size_t>(in.gcount()));
  return parse_rgbd_calibration(text, path, options);
}

void check_intrinsics(const PinholeIntrinsics& intrinsics, std::uint32_t width,
                      std::uint32_t height, std::string_view what) {
  const std::string option(what);
  if ((width != 0 && intrinsics.width != 0 && width != intrinsics.width) ||
      (height != 0 && intrinsics.height != 0 && height != intrinsics.height)) {
    throw InvalidArgument(option, "are for a " + std::to_string(intrinsics.width) + " x " +
                                      std::to_string(intrinsics.height) + " image, the image is " +
                                      std::to_string(width) + " x " + std::to_string(height));
  }
  const std::string problem = intrinsics_problem(intrinsics, width != 0 ? width : intrinsics.width,
                                                 height != 0 ? height : intrinsics.height);
  if (!problem.empty()) throw InvalidArgument(option, problem);
}

void check_undistorted(const PinholeIntrinsics& k, std::string_view what) {
  if (k.k1 != 0 || k.k2 != 0 || k.p1 != 0 || k.p2 != 0 || k.k3 != 0) {
    throw InvalidArgument(std::string(what),
                          "distortion is not modelled: undistort the images first");
  }
}

void check_rigid_pose(const Eigen::Isometry3d& pose, std::string_view what) {
  if (!pose.matrix().allFinite()) throw InvalidArgument(std::string(what), "must be finite");
  if (const auto why = not_rigid(pose.matrix())) {
    throw InvalidArgument(std::string(what), "must be a rigid transform: " + *why);
  }
}

}  // namespace cloudforge
