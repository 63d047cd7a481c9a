#pragma once
// A stage parameter declared once: name, type, default, unit, range or choices, help. The same
// declaration drives JSON validation, --set overrides, `cloudforge stages` and the web editor.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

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

  // "a number > 0", "an integer in [1, 100]", "one of ascii, binary", ...
  std::string expectation() const;
  // An error message when `value` does not fit, or nullopt when it does.
  std::optional<std::string> check(const nlohmann::json& value) const;
  // Parses a command-line text (from --set) into a JSON value of this type; nullopt if it
  // cannot be read as one.
  std::optional<nlohmann::json> parse_text(const std::string& text) const;
  nlohmann::json to_json() const;
};

// Builders that keep stage declarations short and readable.
ParamSpec number_param(std::string name, double def, std::string unit, std::string help);
ParamSpec integer_param(std::string name, long long def, std::string unit, std::string help);
ParamSpec bool_param(std::string name, bool def, std::string help);
ParamSpec string_param(std::string name, std::string def, std::string help);
ParamSpec path_param(std::string name, std::string help);  // required
ParamSpec choice_param(std::string name, std::string def, std::vector<std::string> choices,
                       std::string help);
ParamSpec vector3_param(std::string name, std::vector<double> def, std::string unit,
                        std::string help);
ParamSpec matrix4_param(std::string name, std::string help);  // defaults to identity
ParamSpec points3_param(std::string name, std::string unit, std::string help);  // required

// Range helpers: spec.with_min(0, true) means > 0.
ParamSpec with_range(ParamSpec spec, std::optional<double> min, bool min_exclusive,
                     std::optional<double> max, bool max_exclusive);

}  // namespace cloudforge::pipeline
