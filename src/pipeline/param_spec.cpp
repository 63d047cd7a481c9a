#include "cloudforge/pipeline/param_spec.hpp"

#include <charconv>
#include <cstdlib>
#include <limits>

#include <Eigen/Core>

#include "cloudforge/pipeline/stage_params.hpp"

#include <cmath>
#include <sstream>

#include "pipeline/json_text.hpp"

namespace cloudforge::pipeline {
namespace {

// The fewest digits that read back to `v` (a range of 2 pi reads 6.283185307179586, not 6.28319).
std::string number_text(double v) {
  char text[32];
  return std::string(text, std::to_chars(text, text + sizeof text, v).ptr);
}

using detail::shown;

bool is_integer(const nlohmann::json& v) {
  if (v.is_number_integer()) return true;
  if (!v.is_number_float()) return false;
  const double d = v.get<double>();
  return std::isfinite(d) && d == std::floor(d) && std::abs(d) < 9e15;
}

bool all_numbers(const nlohmann::json& v, std::size_t n) {
  if (!v.is_array() || v.size() != n) return false;
  for (const auto& e : v) {
    if (!e.is_number() || !std::isfinite(e.get<double>())) return false;
  }
  return true;
}

// At least 3 points: an array of [x, y, z] arrays, or one flat array of 3N numbers.
bool all_points3(const nlohmann::json& v) {
  if (!v.is_array() || v.size() < 3) return false;
  if (v[0].is_array()) {
    for (const auto& p : v) {
      if (!all_numbers(p, 3)) return false;
    }
    return true;
  }
  return v.size() >= 9 && v.size() % 3 == 0 && all_numbers(v, v.size());
}

// Why a finite number cannot be stored as a float (it would become infinite or 0), or nullopt.
std::optional<std::string> beyond_float(double d) {
  const double a = std::abs(d);
  if (a > std::numeric_limits<float>::max()) return "beyond single precision (at most 3.4e38)";
  if (a != 0 && a < std::numeric_limits<float>::min()) {
    return "too small for single precision (at least 1.2e-38, or 0)";
  }
  return std::nullopt;
}

// The first number in `v` (a number or nested arrays of them) a float cannot hold.
std::optional<std::string> beyond_float_in(const nlohmann::json& v) {
  if (v.is_number()) return beyond_float(v.get<double>());
  if (v.is_array()) {
    for (const auto& e : v) {
      if (auto why = beyond_float_in(e)) return why;
    }
  }
  return std::nullopt;
}

}  // namespace

const char* param_type_name(ParamType type) {
  switch (type) {
    case ParamType::Bool:
      return "bool";
    case ParamType::Integer:
      return "integer";
    case ParamType::Number:
      return "number";
    case ParamType::String:
      return "string";
    case ParamType::Path:
      return "path";
    case ParamType::Choice:
      return "choice";
    case ParamType::Vector3:
      return "vector3";
    case ParamType::Matrix4:
      return "matrix4";
    case ParamType::Points3:
      return "points3";
  }
  return "?";
}

std::string ParamSpec::expectation() const {
  std::string base;
  switch (type) {
    case ParamType::Bool:
      return "true or false";
    case ParamType::Integer:
      base = "an integer";
      break;
    case ParamType::Number:
      base = "a number";
      break;
    case ParamType::String:
      return "a string";
    case ParamType::Path:
      return "a file path (string)";
    case ParamType::Vector3:
      return "an array of 3 numbers";
    case ParamType::Matrix4:
      return "an array of 16 numbers (a row-major 4x4 rigid transform)";
    case ParamType::Points3:
      return "an array of at least 3 points [x, y, z]";
    case ParamType::Choice: {
      std::string s = "one of ";
      for (std::size_t i = 0; i < choices.size(); ++i) s += (i ? ", " : "") + choices[i];
      return s;
    }
  }
  if (min && max) {
    return base + " in " + (min_exclusive ? "(" : "[") + number_text(*min) + ", " +
           number_text(*max) + (max_exclusive ? ")" : "]");
  }
  if (min) return base + (min_exclusive ? " > " : " >= ") + number_text(*min);
  if (max) return base + (max_exclusive ? " < " : " <= ") + number_text(*max);
  return base;
}

std::optional<std::string> ParamSpec::check(const nlohmann::json& v) const {
  if (auto bad = check_value(v)) return bad;
  if (single_precision) {
    if (auto why = beyond_float_in(v)) {
      return "expected " + expectation() + ", got " + shown(v) + ": " + *why;
    }
  }
  return std::nullopt;
}

std::optional<std::string> ParamSpec::check_value(const nlohmann::json& v) const {
  const std::string wrong = "expected " + expectation() + ", got " + shown(v);
  switch (type) {
    case ParamType::Bool:
      if (!v.is_boolean()) return wrong;
      return std::nullopt;
    case ParamType::String:
    case ParamType::Path:
      if (!v.is_string()) return wrong;
      if (type == ParamType::Path && v.get<std::string>().empty()) return wrong;
      return std::nullopt;
    case ParamType::Choice:
      if (!v.is_string()) return wrong;
      for (const auto& c : choices) {
        if (c == v.get<std::string>()) return std::nullopt;
      }
      return wrong;
    case ParamType::Vector3:
      return all_numbers(v, 3) ? std::nullopt : std::optional(wrong);
    case ParamType::Matrix4:
      if (!all_numbers(v, 16)) return wrong;
      if (auto why = not_rigid(v.get<std::vector<double>>())) {
        return "expected a rigid transform, but " + *why;
      }
      return std::nullopt;
    case ParamType::Points3:
      return all_points3(v) ? std::nullopt : std::optional(wrong);
    case ParamType::Integer:
      if (!is_integer(v)) return wrong;
      break;
    case ParamType::Number:
      if (!v.is_number() || !std::isfinite(v.get<double>())) return wrong;
      break;
  }
  const double d = v.get<double>();
  if (min && (min_exclusive ? !(d > *min) : !(d >= *min))) return wrong;
  if (max && (max_exclusive ? !(d < *max) : !(d <= *max))) return wrong;
  return std::nullopt;
}

std::optional<nlohmann::json> ParamSpec::parse_text(const std::string& text) const {
  switch (type) {
    case ParamType::String:
    case ParamType::Path:
    case ParamType::Choice:
      return nlohmann::json(text);
    default:
      break;
  }
  // Too deep to be any parameter: keep it as text for check() to report, never walk it.
  if (detail::too_deep_at(text)) return nlohmann::json(text);
  // Numbers, booleans and arrays are JSON; "1,2,3" is accepted for vectors too.
  nlohmann::json v = nlohmann::json::parse(text, nullptr, false);
  if (v.is_discarded() &&
      (type == ParamType::Vector3 || type == ParamType::Matrix4 || type == ParamType::Points3)) {
    v = nlohmann::json::parse("[" + text + "]", nullptr, false);
  }
  if (v.is_discarded()) return nlohmann::json(text);  // let check() report the type error
  return v;
}

nlohmann::json ParamSpec::to_json() const {
  nlohmann::json j = {{"name", name},
                      {"type", param_type_name(type)},
                      {"default", default_value},
                      {"unit", unit},
                      {"description", description},
                      {"required", required},
                      {"expects", expectation()}};
  if (min) j["min"] = *min, j["min_exclusive"] = min_exclusive;
  if (max) j["max"] = *max, j["max_exclusive"] = max_exclusive;
  if (!choices.empty()) j["choices"] = choices;
  return j;
}

std::optional<std::string> not_rigid(const std::vector<double>& m) {
  return cloudforge::not_rigid(
      Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(m.data()));
}

nlohmann::json float_json(float v) {
  if (std::isinf(v)) return double_json(v);
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, v).ptr;
  return std::strtod(std::string(text, end).c_str(), nullptr);
}

nlohmann::json double_json(double v) {
  if (std::isinf(v)) {
    return v > 0 ? std::numeric_limits<double>::max() : std::numeric_limits<double>::lowest();
  }
  return v;
}

long long integer_of(const nlohmann::json& v) {
  if (v.is_number_unsigned()) return static_cast<long long>(v.get<std::uint64_t>());
  if (v.is_number_integer()) return v.get<long long>();
  return static_cast<long long>(std::llround(v.get<double>()));
}

Eigen::Matrix4d matrix4_of(const nlohmann::json& v) {
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = v.at(static_cast<std::size_t>(r * 4 + c)).get<double>();
  }
  return m;
}

nlohmann::json matrix4_json(const Eigen::Matrix4d& m) {
  nlohmann::json out = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) out.push_back(m(r, c));
  }
  return out;
}

nlohmann::json ParamCodec<std::vector<Eigen::Vector3f>>::to_json(
    const std::vector<Eigen::Vector3f>& v) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& p : v) out.push_back(ParamCodec<Eigen::Vector3f>::to_json(p));
  return out;
}

std::vector<Eigen::Vector3f> ParamCodec<std::vector<Eigen::Vector3f>>::from_json(
    const nlohmann::json& v) {
  std::vector<double> flat;
  for (const auto& e : v) {
    if (e.is_array()) {
      for (const auto& c : e) flat.push_back(c.get<double>());
    } else {
      flat.push_back(e.get<double>());
    }
  }
  std::vector<Eigen::Vector3f> out;
  for (std::size_t i = 0; i + 2 < flat.size(); i += 3) {
    out.emplace_back(static_cast<float>(flat[i]), static_cast<float>(flat[i + 1]),
                     static_cast<float>(flat[i + 2]));
  }
  return out;
}

}  // namespace cloudforge::pipeline
