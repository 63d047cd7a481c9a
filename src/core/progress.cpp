#include "cloudforge/core/progress.hpp"

#include "cloudforge/core/error.hpp"

namespace cloudforge {

void Progress::check_cancelled() const {
  if (cancel != nullptr && cancel->load(std::memory_order_relaxed)) throw Cancelled();
}

}  // namespace cloudforge
