#pragma once
// `cloudforge run`'s view on stderr: on a terminal a block of progress bars, one per running
// stage, redrawn in place, and a line per finished stage; elsewhere only those lines.
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "cloudforge/pipeline/progress_board.hpp"

namespace cloudforge::cli {

enum class ProgressMode { Auto, Always, Never };  // --progress: bars on a terminal, always, never

class RunTerminal {
 public:
  RunTerminal(bool quiet, ProgressMode mode);
  ~RunTerminal();  // stops the clock, clears the bars
  RunTerminal(const RunTerminal&) = delete;
  RunTerminal& operator=(const RunTerminal&) = delete;

  void operator()(const nlohmann::json& event);  // an EventSink
  void clear();                                  // removes the bars (before the final table)

 private:
  void draw_locked(const std::vector<std::string>& finished);
  double now_s() const;

  const bool quiet_, live_;
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::mutex mutex_;
  std::condition_variable tick_;
  bool stopping_ = false;
  std::size_t drawn_ = 0;  // lines of bars on the screen
  double last_draw_s_ = -1;
  pipeline::ProgressBoard board_;
  std::thread clock_;  // redraws the elapsed times while no event comes
};

}  // namespace cloudforge::cli
