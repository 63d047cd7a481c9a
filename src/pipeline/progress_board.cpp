#include "cloudforge/pipeline/progress_board.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cloudforge/core/printable.hpp"
#include "cloudforge/pipeline/events.hpp"

namespace cloudforge::pipeline {
namespace {

using nlohmann::json;
namespace field = events::field;

// At most `width` characters (UTF-8 aware: never half a character).
std::string clip(const std::string& line, std::size_t width) {
  std::size_t chars = 0;
  for (std::size_t i = 0; i < line.size(); ++i) {
    if ((static_cast<unsigned char>(line[i]) & 0xC0) == 0x80) continue;
    if (chars++ == width) return line.substr(0, i);
  }
  return line;
}

std::string finished_line(const json& e) {
  const std::string_view kind = events::name_of(e);
  const std::string stage = printable(e.value(field::kStage, ""));
  char buf[64];
  if (kind == events::kError) {
    return "  failed    " + stage + ": " + printable(e.value(field::kMessage, ""));
  }
  if (kind == events::kStageCancelled) return "  cancelled " + stage;
  const std::string status = e.value(field::kStatus, "done");
  if (status == "cached") return "  cached    " + stage;  // reused: no time of its own
  std::snprintf(buf, sizeof(buf), " (%.2f s)", e.value(field::kWallS, 0.0));
  return "  " + status + std::string(status.size() < 10 ? 10 - status.size() : 1, ' ') + stage +
         buf;
}

}  // namespace

std::optional<std::string> ProgressBoard::record(const json& e, double now_s) {
  const std::string_view kind = events::name_of(e);
  auto find = [this, &e] {
    const std::string tag = e.value(field::kStage, "");
    return std::find_if(running_.begin(), running_.end(),
                        [&tag](const RunningStage& s) { return s.tag == tag; });
  };
  if (kind == events::kStageStarted) {
    running_.push_back({e.value(field::kStage, ""), 0.0, now_s});
  } else if (kind == events::kProgress) {
    if (auto it = find(); it != running_.end())
      it->fraction = std::clamp(e.value(field::kFraction, 0.0), 0.0, 1.0);
  } else if (kind == events::kStageFinished || kind == events::kError ||
             kind == events::kStageCancelled) {
    if (auto it = find(); it != running_.end()) running_.erase(it);
    return finished_line(e);
  } else if (kind == events::kWarning) {
    const std::string stage = e.contains(field::kStage) ? e.value(field::kStage, "") + ": " : "";
    return "cloudforge: warning: " + printable(stage + e.value(field::kMessage, ""));
  }
  return std::nullopt;
}

std::string format_duration(double seconds) {
  char buf[32];
  seconds = std::max(0.0, seconds);
  if (seconds < 10) {
    std::snprintf(buf, sizeof(buf), "%.1f s", seconds);
  } else if (seconds < 60) {
    std::snprintf(buf, sizeof(buf), "%.0f s", seconds);
  } else if (seconds < 3600) {
    const long s = std::lround(seconds);
    std::snprintf(buf, sizeof(buf), "%ld min %02ld s", s / 60, s % 60);
  } else {
    const long m = std::lround(seconds / 60);
    std::snprintf(buf, sizeof(buf), "%ld h %02ld min", m / 60, m % 60);
  }
  return buf;
}

std::vector<std::string> render_progress_lines(const std::vector<RunningStage>& stages,
                                               double now_s, std::size_t width) {
  constexpr int kBar = 20;
  std::size_t tag_width = 0;
  for (const RunningStage& s : stages) tag_width = std::max(tag_width, s.tag.size());
  std::vector<std::string> lines;
  for (const RunningStage& s : stages) {
    const double f = std::clamp(s.fraction, 0.0, 1.0), elapsed = now_s - s.started_s;
    const int filled = static_cast<int>(f * kBar + 0.5);
    char percent[8];
    std::snprintf(percent, sizeof(percent), "%3d%%", static_cast<int>(f * 100 + 0.5));
    std::string line = "  [" + std::string(static_cast<std::size_t>(filled), '#') +
                       std::string(static_cast<std::size_t>(kBar - filled), '.') + "] " + percent +
                       "  " + printable(s.tag) +
                       std::string(tag_width - std::min(tag_width, s.tag.size()), ' ') + "  " +
                       format_duration(elapsed);
    if (f >= 0.02 && f < 1 && elapsed >= 0.5) {
      line += ", about " + format_duration(elapsed * (1 - f) / f) + " left";
    }
    lines.push_back(clip(line, width));
  }
  return lines;
}

std::string redraw_block(std::size_t drawn, const std::vector<std::string>& finished,
                         const std::vector<std::string>& block) {
  std::string text;
  if (drawn > 0) text += "\033[" + std::to_string(drawn) + "A";
  text += "\r\033[J";
  for (const std::string& line : finished) text += line + "\n";
  for (const std::string& line : block) text += line + "\n";
  return text;
}

}  // namespace cloudforge::pipeline
