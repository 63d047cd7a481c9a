#pragma once
// The stage model: a declaration (name, ports, parameters) and the function that runs it.
#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cloudforge/core/progress.hpp"
#include "cloudforge/pipeline/data.hpp"
#include "cloudforge/pipeline/param_spec.hpp"

namespace cloudforge::pipeline {

// A problem with one parameter's value, found by a stage's own check.
struct ParamProblem {
  std::string param;
  std::string message;
  // The other parameters it involves (max for "min must be <= max"): validation reports it at
  // the first of them all the user gave, so it names what they typed.
  std::vector<std::string> also = {};
  bool warning = false;  // a note (a value that is ignored), not an error
};

struct PortSpec {
  std::string name;
  PortTypes types = kPointCloud;
  bool variadic = false;  // takes one or more inputs (e.g. a merge)
};

// Parameter values after validation: every declared parameter present (defaults filled in).
class ParamValues {
 public:
  ParamValues() = default;
  explicit ParamValues(nlohmann::json values) : values_(std::move(values)) {}
  double number(const std::string& name) const { return values_.at(name).get<double>(); }
  long long integer(const std::string& name) const { return values_.at(name).get<long long>(); }
  bool flag(const std::string& name) const { return values_.at(name).get<bool>(); }
  std::string text(const std::string& name) const { return values_.at(name).get<std::string>(); }
  std::vector<double> numbers(const std::string& name) const {
    return values_.at(name).get<std::vector<double>>();
  }
  bool has(const std::string& name) const {
    return values_.contains(name) && !values_[name].is_null();
  }
  const nlohmann::json& json() const { return values_; }

 private:
  nlohmann::json values_ = nlohmann::json::object();
};

// What a running stage may use besides its inputs and parameters.
struct StageContext {
  Progress progress;                             // report fraction; honours cancellation
  std::function<void(const std::string&)> warn;  // non-fatal problems, shown and logged
};

enum class StageKind { Reader, Filter, Writer };

struct StageDefinition {
  std::string name;         // dotted, PDAL style: readers.pcd, filters.voxel, writers.ply
  std::string description;  // one line
  StageKind kind = StageKind::Filter;
  std::vector<PortSpec> inputs;
  PortTypes output = kPointCloud;  // one output per stage; writers pass their input through
  std::vector<ParamSpec> params;
  std::vector<std::string> adds_attributes;  // per-point arrays or fields the stage creates
  // For readers and writers: the file extensions a bare filename maps to this stage.
  std::vector<std::string> extensions;
  // String parameters holding file patterns the stage reads (frames/*_depth.png), and ones
  // naming files it writes besides a writer's filename (a trajectory): validation checks them
  // with the pipeline's other files (no output may replace an input, read-only targets refused).
  std::vector<std::string> input_patterns, output_files;
  // For readers: the output type depends on the file (readers.auto); report it from params.
  std::function<PortTypes(const ParamValues&)> output_for;
  std::function<Data(const std::vector<Data>& inputs, const ParamValues&, StageContext&)> run;
  // Checks across parameters (min <= max, view < views), run at validation on values that each
  // passed their own check: the problems as (parameter, message). May be empty.
  std::function<std::vector<ParamProblem>(const ParamValues&)> check;
  // For stages declared with StageParams: the options struct filled from `values` (defaults
  // filled in), read back field by field. The registry test proves defaults and choice names
  // round-trip through it. Empty for stages without parameters.
  std::function<nlohmann::json(const nlohmann::json& values)> bound_fields;

  const ParamSpec* param(const std::string& n) const;
  nlohmann::json to_json() const;
};

}  // namespace cloudforge::pipeline
