#pragma once
// A pipeline run's events kept for the live monitor: appended by the executor's sink (or by a
// thread following events.jsonl) and read by every connected page from any index on.
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace cloudforge::viewer {

class EventLog {
 public:
  void append(const nlohmann::json& event);
  // The events from index `from` on, as JSON text; waits up to `timeout` while there are none
  // and the log is open.
  std::vector<std::string> wait_since(std::size_t from, std::chrono::milliseconds timeout) const;
  // No more events will come (the run ended or the log file was read to its end).
  void close();
  bool closed() const;
  std::size_t size() const;

 private:
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::vector<std::string> events_;
  bool closed_ = false;
};

}  // namespace cloudforge::viewer
