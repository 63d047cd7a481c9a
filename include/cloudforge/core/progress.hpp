#pragma once
// Progress reporting and cancellation for long operations.
#include <atomic>
#include <functional>
#include <string_view>

namespace cloudforge {

// Passed by value to every long-running function; both members are optional.
struct Progress {
  // Called with the fraction done in [0, 1] and a short message; may be called from any thread
  // but never concurrently.
  std::function<void(double fraction, std::string_view message)> report;
  // When set and true, the operation stops by throwing Cancelled.
  const std::atomic<bool>* cancel = nullptr;

  void update(double fraction, std::string_view message = {}) const {
    if (report) report(fraction, message);
  }
  // Throws Cancelled when the flag is raised.
  void check_cancelled() const;
};

}  // namespace cloudforge
