#include "run_terminal.hpp"

#include <sys/ioctl.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "cloudforge/pipeline/events.hpp"

namespace cloudforge::cli {
namespace {

bool is_terminal() {
  const char* term = std::getenv("TERM");
  return ::isatty(STDERR_FILENO) == 1 && !(term && std::strcmp(term, "dumb") == 0);
}

std::size_t terminal_width() {
  winsize size{};
  if (::ioctl(STDERR_FILENO, TIOCGWINSZ, &size) == 0 && size.ws_col > 0) return size.ws_col;
  return 80;
}

void write_all(const std::string& text) {
  std::fwrite(text.data(), 1, text.size(), stderr);
  std::fflush(stderr);
}

}  // namespace

RunTerminal::RunTerminal(bool quiet, ProgressMode mode)
    : quiet_(quiet),
      live_(!quiet &&
            (mode == ProgressMode::Always || (mode == ProgressMode::Auto && is_terminal()))) {
  if (!live_) return;
  clock_ = std::thread([this] {
    std::unique_lock lock(mutex_);
    while (!tick_.wait_for(lock, std::chrono::milliseconds(250), [this] { return stopping_; })) {
      if (!board_.running().empty()) draw_locked({});
    }
  });
}

RunTerminal::~RunTerminal() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  tick_.notify_all();
  if (clock_.joinable()) clock_.join();
  clear();
}

double RunTerminal::now_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void RunTerminal::operator()(const nlohmann::json& e) {
  if (quiet_) return;
  std::lock_guard lock(mutex_);
  const std::optional<std::string> line = board_.record(e, now_s());
  if (!live_) {
    if (line) write_all(*line + "\n");
    return;
  }
  // Progress alone redraws at most ten times a second; a stage that starts or ends at once.
  if (!line && pipeline::events::is(e, pipeline::events::kProgress) && now_s() - last_draw_s_ < 0.1)
    return;
  draw_locked(line ? std::vector<std::string>{*line} : std::vector<std::string>{});
}

void RunTerminal::draw_locked(const std::vector<std::string>& finished) {
  // One column short of the width: a full line would wrap on some terminals and the block's
  // height would be wrong.
  const auto block =
      pipeline::render_progress_lines(board_.running(), now_s(), terminal_width() - 1);
  write_all(pipeline::redraw_block(drawn_, finished, block));
  drawn_ = block.size();
  last_draw_s_ = now_s();
}

void RunTerminal::clear() {
  std::lock_guard lock(mutex_);
  if (drawn_ > 0) write_all(pipeline::redraw_block(drawn_, {}, {}));
  drawn_ = 0;
}

}  // namespace cloudforge::cli
