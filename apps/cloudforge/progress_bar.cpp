#include <unistd.h>

#include "cli_context.hpp"
#include "cloudforge/core/printable.hpp"
#include "cloudforge/pipeline/progress_board.hpp"

namespace cloudforge::cli {

ProgressBar::ProgressBar(std::string label, bool quiet)
    : label_(std::move(label)),
      enabled_(!quiet && ::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

ProgressBar::~ProgressBar() {
  if (drawn_) std::fprintf(stderr, "\r\033[K");
}

Progress ProgressBar::progress() {
  Progress p;
  if (enabled_) p.report = [this](double fraction, std::string_view) { draw(fraction); };
  return p;
}

void ProgressBar::draw(double fraction) {
  const auto now = std::chrono::steady_clock::now();
  // Quick operations stay silent; long ones redraw at most ten times a second.
  if (now - start_ < std::chrono::seconds(1) || now - last_draw_ < std::chrono::milliseconds(100)) {
    return;
  }
  last_draw_ = now;
  drawn_ = true;
  // The same bar, elapsed time and estimate as `cloudforge run` draws for each stage.
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const auto lines = pipeline::render_progress_lines({{label_, fraction, 0.0}}, elapsed, 79);
  std::fprintf(stderr, "\r\033[K%s", lines[0].c_str());
  std::fflush(stderr);
}

void note(const GlobalOptions& global, const std::string& message) {
  if (!global.quiet) std::fprintf(stderr, "cloudforge: %s\n", message.c_str());
}

void print_error(const std::string& message) {
  std::fprintf(stderr, "cloudforge: error: %s\n", printable(message).c_str());
}

}  // namespace cloudforge::cli
