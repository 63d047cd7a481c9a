#include <unistd.h>

#include "cli_context.hpp"
#include "cloudforge/core/printable.hpp"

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
  const int width = 30;
  const int filled = static_cast<int>(fraction * width + 0.5);
  std::fprintf(stderr, "\r%s [%.*s%*s] %3d%%", label_.c_str(), filled,
               "##############################", width - filled, "",
               static_cast<int>(fraction * 100 + 0.5));
  std::fflush(stderr);
}

void note(const GlobalOptions& global, const std::string& message) {
  if (!global.quiet) std::fprintf(stderr, "cloudforge: %s\n", message.c_str());
}

void print_error(const std::string& message) {
  std::fprintf(stderr, "cloudforge: error: %s\n", printable(message).c_str());
}

}  // namespace cloudforge::cli
