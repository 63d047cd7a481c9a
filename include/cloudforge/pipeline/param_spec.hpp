#pragma once
// A stage parameter declared once: name, type, default, unit, range or choices, help. The same
// declaration drives JSON validation, --set overrides, `cloudforge stages` and the web editor.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "cloudforge/core/transform.hpp"

namespace cloudforge::pipeline {

enum class ParamType { Bool, Integer, Number, String, Path, Choice, Vector3, Matrix4, Points3 };

// "bool", "integer", "number", "string", "path", "choice", "vector3", "matrix4", "points3" (at
// least 3 points: [[x, y, z], ...], or the same numbers as one flat array).
const char* param_type_name(ParamType type);

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::Number;
  nlohmann::json default_value;    // null: required (when `required`) or absent
  std::string unit;                // "m", "px", "points", ...; empty when unitless
  std::string description;         // one line
  std::optional<double> min, max;  // numeric range
  bool min_exclusive = false, max_exclusive = false;
  std::vector<std::string> choices;  // for Choice
  bool required = false;
  // Stored as float: every number must fit one (|x| <= 3.4e38, and not so small it becomes 0).
  bool single_precision = false;

  // "a number > 0", "an integer in [1, 100]", "one of ascii, binary", ...
  std::string expectation() const;
  // Ranges, chained onto a declaration: `.above(0)` is > 0, `.in(1, 100)` is [1, 100].
  ParamSpec& above(double v) { return set_min(v, true); }
  ParamSpec& at_least(double v) { return set_min(v, false); }
  ParamSpec& below(double v) { return set_max(v, true); }
  ParamSpec& at_most(double v) { return set_max(v, false); }
  ParamSpec& in(double lo, double hi) { return set_min(lo, false).set_max(hi, false); }
  // No default: a pipeline must give it (a scale no default suits, like an alpha radius).
  ParamSpec& no_default() {
    required = true;
    default_value = nullptr;
    return *this;
  }
  ParamSpec& set_min(double v, bool exclusive) {
    min = v, min_exclusive = exclusive;
    return *this;
  }
  ParamSpec& set_max(double v, bool exclusive) {
    max = v, max_exclusive = exclusive;
    return *this;
  }
  // An error message when `value` does not fit, or nullopt when it does.
  std::optional<std::string> check(const nlohmann::json& value) const;
  // check() without the single-precision test.
  std::optional<std::string> check_value(const nlohmann::json& value) const;
  // Parses a command-line text (from --set) into a JSON value of this type; nullopt if it
  // cannot be read as one.
  std::optional<nlohmann::json> parse_text(const std::string& text) const;
  nlohmann::json to_json() const;
};

// Every matrix4 parameter is rigid as core/transform.hpp's not_rigid() defines it.
inline constexpr double kRigidTolerance = cloudforge::kRigidTolerance;
// Why the row-major 4x4 `m` (16 finite numbers) is not rigid, or nullopt when it is.
std::optional<std::string> not_rigid(const std::vector<double>& m);

// JSON values of the field types parameters bind to (see stage_params.hpp).
nlohmann::json float_json(float v);    // the fewest digits that read back: 0.01f -> 0.01
nlohmann::json double_json(double v);  // +-infinity as the largest finite double (JSON has none)
long long integer_of(const nlohmann::json& v);        // an integer-valued number (5 or 5.0)
Eigen::Matrix4d matrix4_of(const nlohmann::json& v);  // a row-major 4x4 (16 numbers)
nlohmann::json matrix4_json(const Eigen::Matrix4d& m);

}  // namespace cloudforge::pipeline
