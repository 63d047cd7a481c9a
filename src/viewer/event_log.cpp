// Run events shared between the executor's thread and the monitor pages.
#include "cloudforge/viewer/event_log.hpp"

namespace cloudforge::viewer {

void EventLog::append(const nlohmann::json& event) {
  std::string text = event.dump();
  {
    std::lock_guard lock(mutex_);
    events_.push_back(std::move(text));
  }
  changed_.notify_all();
}

std::vector<std::string> EventLog::wait_since(std::size_t from,
                                              std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, timeout, [&] { return events_.size() > from || closed_; });
  if (from >= events_.size()) return {};
  return {events_.begin() + static_cast<std::ptrdiff_t>(from), events_.end()};
}

void EventLog::close() {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
  }
  changed_.notify_all();
}

bool EventLog::closed() const {
  std::lock_guard lock(mutex_);
  return closed_;
}

std::size_t EventLog::size() const {
  std::lock_guard lock(mutex_);
  return events_.size();
}

}  // namespace cloudforge::viewer
