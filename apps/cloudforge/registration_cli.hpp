#pragma once
// What `register` and `merge` share: choice options from the library's name tables, a JSON-lines
// progress file, and how a registration result is reported.
#include <fstream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/named_values.hpp"
#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/core/transform.hpp"
#include "cloudforge/registration/register_pair.hpp"

namespace cloudforge::cli {

// --NAME VALUE where VALUE must be one of `table`'s names.
template <typename T, std::size_t N>
void add_choice_option(CLI::App* sub, const std::string& flag, std::string& value,
                       const NamedValue<T> (&table)[N], const std::string& help) {
  std::string names;
  for (const auto& e : table) names += (names.empty() ? "" : ", ") + std::string(e.name);
  sub->add_option(flag, value, help + ": " + names)
      ->capture_default_str()
      ->check(CLI::IsMember(names_of<T>(table)));
}

// Progress events (the run-events schema's `progress`, stage `stage`) written to `path` as JSON
// lines while an operation runs, and a final `pipeline_finished`; nothing when `path` is empty.
class EventFile {
 public:
  EventFile(const std::string& path, std::string stage);
  // `inner` (the progress bar) still gets every report.
  Progress progress(Progress inner);
  void finish(bool ok);

 private:
  struct State;
  std::shared_ptr<State> state_;
};

// JSON has no NaN: a measure that does not apply (plane RMSE without normals, ...) is null.
nlohmann::json finite_or_null(double x);

// Before any work: an output (flag, path; empty paths skipped) that would replace an input or
// another output, or whose folder does not exist, is a usage error naming the flag.
void check_outputs(const std::vector<std::string>& inputs,
                   const std::vector<std::pair<std::string, std::string>>& outputs);

// Each cloud read for registration must have 3 finite points: an IoError naming the file.
void require_points(const PointCloud& cloud, const std::string& path);

// The report on stdout: verdict, fitness, RMSE, iterations, the 4x4; as one JSON object with
// `json`.
void print_pair_report(const PairRegistration& r, const std::string& source,
                       const std::string& target, bool json);

// The error an untrusted result exits with: its reasons and how to keep it anyway.
Error untrusted_error(const Trust& trust);

}  // namespace cloudforge::cli
