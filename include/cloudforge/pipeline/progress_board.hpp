#pragma once
// What a terminal shows of a running pipeline, as text: a bar per running stage with its elapsed
// time and an estimate of the time left, the line each stage leaves when it ends, and the ANSI
// text that redraws the block of bars in place. No terminal needed: the CLI writes the text.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace cloudforge::pipeline {

struct RunningStage {
  std::string tag;
  double fraction = 0;   // 0..1, from the stage's progress events
  double started_s = 0;  // on the caller's clock
};

// Follows a run's events (in order; `now_s` on any clock that only moves forward).
class ProgressBoard {
 public:
  // Updates the running stages; returns the line to print for good when a stage ends (done,
  // cached, failed, cancelled) or warns, nullopt otherwise.
  std::optional<std::string> record(const nlohmann::json& event, double now_s);
  // In the order the stages started.
  const std::vector<RunningStage>& running() const { return running_; }

 private:
  std::vector<RunningStage> running_;
};

// "0.4 s", "12 s", "3 min 05 s", "1 h 02 min".
std::string format_duration(double seconds);

// One line per running stage, at most `width` columns:
// "  [########............]  40%  voxel   2.0 s, about 3.0 s left". The estimate needs 2 % done
// and half a second gone (before that a guess would mislead).
std::vector<std::string> render_progress_lines(const std::vector<RunningStage>& stages,
                                               double now_s, std::size_t width);

// Replaces the block of `drawn` lines last written (the cursor on the line below it) with
// `finished` lines, kept for good, and below them the new `block`: cursor up, clear to the end
// of the screen, then the lines.
std::string redraw_block(std::size_t drawn, const std::vector<std::string>& finished,
                         const std::vector<std::string>& block);

}  // namespace cloudforge::pipeline
