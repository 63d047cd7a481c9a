#pragma once
// What every subcommand shares: global flags and the terminal progress bar.
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/progress.hpp"

namespace cloudforge::cli {

// A mistake in how a command was called that CLI11 cannot see (a repeated --var): exit 2.
class UsageError : public Error {
 public:
  using Error::Error;
};

struct GlobalOptions {
  std::size_t threads = 0;  // 0: all hardware threads
  bool quiet = false;
};

// A one-line progress bar on stderr, drawn only for operations that run longer than a second,
// only on a terminal and never with --quiet.
class ProgressBar {
 public:
  ProgressBar(std::string label, bool quiet);
  ~ProgressBar();
  Progress progress();

 private:
  void draw(double fraction);
  std::string label_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

// Each subcommand registers itself on the app and returns the function that runs it.
using Runner = std::function<int()>;
Runner add_info_command(CLI::App& app, const GlobalOptions& global);
Runner add_convert_command(CLI::App& app, const GlobalOptions& global);
Runner add_sample_command(CLI::App& app, const GlobalOptions& global);
Runner add_run_command(CLI::App& app, const GlobalOptions& global);
Runner add_validate_command(CLI::App& app, const GlobalOptions& global);
Runner add_stages_command(CLI::App& app, const GlobalOptions& global);
Runner add_filter_command(CLI::App& app, const GlobalOptions& global);
Runner add_features_command(CLI::App& app, const GlobalOptions& global);
Runner add_normals_command(CLI::App& app, const GlobalOptions& global);
Runner add_view_command(CLI::App& app, const GlobalOptions& global);
Runner add_serve_command(CLI::App& app, const GlobalOptions& global);
Runner add_monitor_command(CLI::App& app, const GlobalOptions& global);
Runner add_register_command(CLI::App& app, const GlobalOptions& global);
Runner add_merge_command(CLI::App& app, const GlobalOptions& global);
Runner add_compare_command(CLI::App& app, const GlobalOptions& global);
Runner add_sfm_command(CLI::App& app, const GlobalOptions& global);
Runner add_sfm_compare_command(CLI::App& app, const GlobalOptions& global);
Runner add_mesh_command(CLI::App& app, const GlobalOptions& global);
Runner add_segment_command(CLI::App& app, const GlobalOptions& global);
Runner add_rgbd_command(CLI::App& app, const GlobalOptions& global);
Runner add_fuse_command(CLI::App& app, const GlobalOptions& global);

// Prints a note to stderr unless --quiet.
void note(const GlobalOptions& global, const std::string& message);
// Prints "cloudforge: error: MESSAGE" on stderr, with control characters and invalid UTF-8 of
// the message escaped (names and values in it may come from a file).
void print_error(const std::string& message);

}  // namespace cloudforge::cli
