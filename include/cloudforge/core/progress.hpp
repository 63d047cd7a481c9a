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
  // The same reporter for one part of a longer job: fractions in [0, 1] (clamped) are mapped
  // onto [begin, end] of the whole, so a multi-step job reports one rising fraction.
  Progress part(double begin, double end) const {
    Progress p = *this;
    if (report) {
      p.report = [inner = report, begin, end](double f, std::string_view message) {
        inner(begin + (end - begin) * (f < 0 ? 0 : f > 1 ? 1 : f), message);
      };
    }
    return p;
  }
};

}  // namespace cloudforge
